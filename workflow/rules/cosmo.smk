"""The cluster runs (paper sec. 4) from the zoom ICs, and their tables (solver/analysis/cluster.py):
the six schemes at `standard`, `cleaned` and `pm05_cleaned` at `high`. Settings: the `cosmo` entry
of config/scales/{scale}.yaml."""


rule cosmo_params:
    """The solver's parameter file of one cluster run."""
    output:
        f"{COSMO_RUN}/params.yaml",
    params:
        run=lambda wc: cosmo_entry(wc)["params"],
    log:
        f"{COSMO_RUN}/params.log",
    threads: 1
    resources:
        mem_mb=200,
        runtime=1,
    localrule: True
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/write_params.py"


rule run_cosmo:
    """One cluster run from z_start to z = 0: final.h5, snapshots (z = 3 to 0 evenly in
    log10(1 + z)) and diagnostics.csv."""
    input:
        f"{COSMO_RUN}/params.yaml",
        ics=f"{ICS}/{{resolution}}/particles.h5",
    output:
        final=f"{COSMO_RUN}/final.h5",
        diagnostics=f"{COSMO_RUN}/diagnostics.csv",
        snapshots=directory(f"{COSMO_RUN}/snapshots"),
    params:
        solver_version=SOLVER_VERSION,  # a new solver version reruns the simulations
    log:
        f"{COSMO_RUN}/run.log",
    benchmark:
        f"{COSMO_RUN}/benchmark.tsv"
    threads: lambda wc: cosmo_entry(wc)["threads"]
    priority: longest_first
    resources:
        mem_mb=lambda wc: cosmo_entry(wc)["resources"]["mem_mb"],
        runtime=lambda wc: cosmo_entry(wc)["resources"]["runtime"],
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/run_solver.py"


rule cluster_history:
    """M200, eps_mag and the divergence error of the most massive progenitor, z = 3 to 0."""
    input:
        final=f"{COSMO_RUN}/final.h5",
        snapshots=f"{COSMO_RUN}/snapshots",
    output:
        f"{COSMO_RUN}/history.csv",
    params:
        module="cluster",
        table="history_table",
    log:
        f"{COSMO_RUN}/history.log",
    threads: 1
    resources:
        mem_mb=lambda wc: cosmo_entry(wc)["analysis"]["mem_mb"],
        runtime=lambda wc: cosmo_entry(wc)["analysis"]["runtime"],
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/table.py"


rule cluster_profiles:
    """Radial profiles of |B|, the applied resistivity and the divergence error at z = 0."""
    input:
        final=f"{COSMO_RUN}/final.h5",
    output:
        f"{COSMO_RUN}/profiles.csv",
    params:
        module="cluster",
        table="profiles_table",
    log:
        f"{COSMO_RUN}/profiles.log",
    threads: 1
    resources:
        mem_mb=lambda wc: cosmo_entry(wc)["analysis"]["mem_mb"],
        runtime=lambda wc: cosmo_entry(wc)["analysis"]["runtime"],
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/table.py"


rule cluster_slices:
    """Density, |B| and divergence-error slices through the halo centre (xy) at z = 0."""
    input:
        final=f"{COSMO_RUN}/final.h5",
    output:
        f"{COSMO_RUN}/slices.h5",
    params:
        module="cluster",
        table="slices_table",
        args=lambda wc: cosmo_entry(wc)["slices"],
    log:
        f"{COSMO_RUN}/slices.log",
    threads: lambda wc: cosmo_entry(wc)["threads"]
    resources:
        mem_mb=lambda wc: cosmo_entry(wc)["analysis"]["mem_mb"],
        runtime=lambda wc: cosmo_entry(wc)["analysis"]["runtime"],
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/table.py"


rule cluster_emission:
    """Synthetic X-ray and 1.4 GHz radio maps (xy, xz, yz) and the I_R - I_X fits (sec. 4.3)."""
    input:
        final=f"{COSMO_RUN}/final.h5",
    output:
        f"{COSMO_RUN}/emission.h5",
        f"{COSMO_RUN}/emission_fit.csv",
    params:
        module="cluster",
        table="emission_table",
        args=lambda wc: cosmo_entry(wc)["emission"],
    log:
        f"{COSMO_RUN}/emission.log",
    threads: lambda wc: cosmo_entry(wc)["threads"]
    resources:
        mem_mb=lambda wc: cosmo_entry(wc)["analysis"]["mem_mb"],
        runtime=lambda wc: cosmo_entry(wc)["analysis"]["runtime"],
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/table.py"
