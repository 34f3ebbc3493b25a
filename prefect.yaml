# The monthly deployment of the whole pipeline. With a Prefect server (`prefect server start`,
# PREFECT_API_URL pointing at it): `vessel-pinn serve` serves this flow on this schedule; or
# `prefect deploy --name monthly` with a work pool. Without one, `vessel-pinn run` runs it once.
name: vessel-pinn
prefect-version: 3.9.4

deployments:
  - name: monthly
    description: Ingest new dumps from <data-dir>/inbox, prepare, train the grid, report.
    entrypoint: flows/deploy.py:monthly_flow
    parameters:
      files: []
      config_path: flows/configs/monthly.toml
      data_dir: data
      build_dir: reports/build
    schedules:
      - cron: "0 3 2 * *"
        timezone: UTC
    work_pool:
      name: default
