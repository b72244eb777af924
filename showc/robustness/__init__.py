"""Monte Carlo robustness campaigns: many disturbed flights of one show, on Dask.

Modules, in import order:

``trials``  ``CampaignOptions``, the trial seeds, ``run_trial`` (one disturbed flight, the
            task a worker runs) and ``replay`` (a trial as a compiled show, for preview)
``report``  ``CampaignReport``: collision-free rate with a Wilson interval, percentiles of
            minimum separation and formation error, near misses, the worst trial
``runner``  ``run_campaign``: the trials on a Dask cluster (local or ``scheduler`` address)
``plot``    the report as a figure (matplotlib)
"""
