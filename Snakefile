"""Reproduction of Barnes et al. (2018, MNRAS 476, 2890): config -> runs -> tables -> figures.

    snakemake --cores 2                      # the default scale (laptop)
    snakemake --cores 2 --config scale=ci    # minutes
"""
from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"


include: "workflow/rules/common.smk"


coerce_numbers(config)  # sigma: 1e-6 is a number (YAML 1.1 reads it as a string)
with config_errors("config"):
    validate(config, "workflow/schemas/config.schema.yaml")
scale_config(config["scale"])  # load and check config/scales/{scale}.yaml before any job


include: "workflow/rules/ics.smk"
include: "workflow/rules/cosmo.smk"
include: "workflow/rules/idealized.smk"
include: "workflow/rules/analysis.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/sweep.smk"


onsuccess:
    print("\n".join(run_summary(config["scale"])))


rule all:
    input:
        figures(["validation_sod", "validation_sedov", "validation_gravity"]),
        figures(mhd_figures()),
        zoom_products(config["scale"]),
        figures(cluster_figures()),
        figures(["sweep_sigma"]),
        f"results/{config['scale']}/claims.csv",
    default_target: True
