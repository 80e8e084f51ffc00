# Workflow configuration (validated by workflow/schemas/config.schema.yaml; every key has a
# default there). Override on the command line, e.g. `snakemake --cores 2 --config scale=ci`.

# ci (minutes, for CI) | laptop (every figure on 2 cores in hours) | paper (cluster)
scale: laptop

# The paper's Table 1 schemes run in the MHD tests and the cluster runs.
schemes: [standard, control, constant, cleaned, pm05_cleaned, tp13_cleaned]

# The cluster runs' resolutions (sec. 4): standard (the six schemes; required) and high (Cleaned
# and PM05 cleaned at 8x the mass resolution, sec. 4.2: Figs 9-11 and their claims), the DAG's
# longest jobs; without `high` those figures are not made and the scorecard marks their claims
# as not measured.
resolutions: [standard, high]

# Hyperbolic cleaning parameter sigma of the main runs (eq. 6), > 0.
sigma: 1.0

# The sigma sweep (sec. 2.2: the paper tested sigma in [0.2, 5]): the values, and the runs it
# repeats at each, with the `cleaned` scheme: orszag_tang (the vortex), cluster (the
# standard-resolution cluster). Results: results/{scale}/sweep/, figures/sweep_sigma.pdf.
sweep:
  sigma: [0.2, 0.5, 1.0, 2.0, 5.0]
  setups: [orszag_tang, cluster]
