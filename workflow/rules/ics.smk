"""The zoom initial conditions (paper sec. 4; solver/ics/build.py): the selection run (the
parent sphere, refined about its centre) to z = 0, the halos nearest the target, a DM-only zoom
of each candidate in turn until one holds the target at z = 0 uncontaminated (checkpoints), its
Lagrangian masks, and the refined ICs of each resolution with their GRAFIC levels.
Settings: the `zoom` entry of config/scales/{scale}.yaml."""


wildcard_constraints:
    resolution="standard|high",
    stage="parent|standard|high|candidate_[0-9]+",
    k="[0-9]+",


rule zoom_parent:
    """The selection run's ICs at z_start (dark matter only: the parent sphere refined by
    select_factors within select_radii), and its GRAFIC levels."""
    output:
        particles=f"{ICS}/parent/particles.h5",
        grafic=directory(f"{ICS}/parent/grafic"),
    params:
        ics=lambda wc: zoom_entry(wc)["ics"],
    log:
        f"{ICS}/parent/ics.log",
    threads: lambda wc: zoom_entry(wc)["job"]["threads"]
    resources:
        mem_mb=lambda wc: zoom_entry(wc)["job"]["resources"]["mem_mb"],
        runtime=lambda wc: zoom_entry(wc)["job"]["resources"]["runtime"],
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/zoom.py"


rule zoom_run_params:
    """The solver's parameter file of the parent run or of a zoom's check run."""
    output:
        f"{ICS}/{{stage}}/run/params.yaml",
    params:
        run=lambda wc: zoom_run_entry(wc)["params"],
    log:
        f"{ICS}/{{stage}}/run/params.log",
    threads: 1
    resources:
        mem_mb=200,
        runtime=1,
    localrule: True
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/write_params.py"


rule zoom_run:
    """The parent to z = 0 (dark matter only), or a zoom's DM-only check run."""
    input:
        f"{ICS}/{{stage}}/run/params.yaml",
        ics=lambda wc: zoom_run_entry(wc)["params"]["ics_file"],
    output:
        final=f"{ICS}/{{stage}}/run/final.h5",
        diagnostics=f"{ICS}/{{stage}}/run/diagnostics.csv",
        snapshots=directory(f"{ICS}/{{stage}}/run/snapshots"),
    params:
        solver_version=SOLVER_VERSION,  # a new solver version reruns the simulations
    log:
        f"{ICS}/{{stage}}/run/run.log",
    benchmark:
        f"{ICS}/{{stage}}/run/benchmark.tsv"
    threads: lambda wc: zoom_run_entry(wc)["threads"]
    resources:
        mem_mb=lambda wc: zoom_run_entry(wc)["resources"]["mem_mb"],
        runtime=lambda wc: zoom_run_entry(wc)["resources"]["runtime"],
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/run_solver.py"


checkpoint zoom_candidates:
    """The halos of the evolved selection run nearest the target M200 (`candidates` of them)
    and the Lagrangian masks of each."""
    input:
        final=f"{ICS}/parent/run/final.h5",
    output:
        candidates=f"{ICS}/candidates.json",
        masks=directory(f"{ICS}/candidates"),
    params:
        ics=lambda wc: zoom_entry(wc)["ics"],
    log:
        f"{ICS}/candidates.log",
    threads: 1
    resources:
        mem_mb=lambda wc: zoom_entry(wc)["job"]["resources"]["mem_mb"],
        runtime=lambda wc: zoom_entry(wc)["job"]["resources"]["runtime"],
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/zoom.py"


rule zoom_candidate_ics:
    """The DM-only `standard` zoom of candidate k, for its check run."""
    input:
        masks=f"{ICS}/candidates",
    output:
        particles_dm=f"{ICS}/candidate_{{k}}/particles_dm.h5",
    params:
        ics=lambda wc: zoom_entry(wc)["ics"],
    log:
        f"{ICS}/candidate_{{k}}/ics.log",
    threads: lambda wc: zoom_entry(wc)["job"]["threads"]
    resources:
        mem_mb=lambda wc: zoom_entry(wc)["job"]["resources"]["mem_mb"],
        runtime=lambda wc: zoom_entry(wc)["job"]["resources"]["runtime"],
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/zoom.py"


checkpoint zoom_verdict:
    """Whether candidate k's zoom holds the target at z = 0 (M200 within m200_tolerance, no
    low-resolution particle within clean_r200 r200), and its contamination table (low-resolution
    mass fractions within 1-5 r200)."""
    input:
        final=f"{ICS}/candidate_{{k}}/run/final.h5",
        candidates=f"{ICS}/candidates.json",
    output:
        verdict=f"{ICS}/candidate_{{k}}/verdict.json",
        contamination=f"{ICS}/candidate_{{k}}/contamination.csv",
    params:
        ics=lambda wc: zoom_entry(wc)["ics"],
    log:
        f"{ICS}/candidate_{{k}}/verdict.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=5,
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/zoom.py"


rule zoom_halo:
    """The chosen halo (halo.json: its parent halo, its zoom's z = 0 halo and every candidate
    tried), its masks, and its zoom's contamination table as the `standard` zoom's."""
    input:
        unpack(chosen_candidate),
    output:
        halo=f"{ICS}/halo.json",
        masks=f"{ICS}/masks.npz",
        contamination=f"{ICS}/standard/contamination.csv",
    log:
        f"{ICS}/halo.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/zoom.py"


rule zoom_ics:
    """The refined particle ICs of one resolution (gas in the finest level), the same without
    gas for the check run, and one GRAFIC folder a level."""
    input:
        masks=f"{ICS}/masks.npz",
    output:
        particles=f"{ICS}/{{resolution}}/particles.h5",
        particles_dm=f"{ICS}/{{resolution}}/particles_dm.h5",
        grafic=directory(f"{ICS}/{{resolution}}/grafic"),
    params:
        ics=lambda wc: zoom_entry(wc)["ics"],
    log:
        f"{ICS}/{{resolution}}/ics.log",
    threads: lambda wc: zoom_entry(wc)["job"]["threads"]
    priority: longest_first
    resources:
        mem_mb=lambda wc: zoom_entry(wc)["job"]["resources"]["mem_mb"],
        runtime=lambda wc: zoom_entry(wc)["job"]["resources"]["runtime"],
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/zoom.py"
