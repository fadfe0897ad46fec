"""Campaigns (issue 14): one scenario run many times with dispersed or swept parameters, on Dask.

``schema``: the campaign TOML file; ``sampling``: scenario paths, the per-run seeds and draws;
``execute``: one run, from its number to its record (what a Dask worker calls); ``store``: the output
folder (per-run JSON records, ``campaign.json``, ``runs.parquet``); ``dask_runner``: the runs on a
``dask.distributed`` cluster, local or given by its scheduler's address.
"""

from .schema import Campaign, CampaignError, load_campaign
