"""Tables from the runs' snapshots (solver/analysis/), written as CSV beside the runs."""
SOD = "results/{scale}/idealized/sod/{scheme}{variant}"
SEDOV = "results/{scale}/idealized/sedov/{scheme}{variant}"
SHOCKTUBE_1B = "results/{scale}/idealized/shocktube_1b"
EVRARD = "results/{scale}/idealized/evrard/hydro"
ZELDOVICH = "results/{scale}/idealized/zeldovich/hydro"


rule sod_profile:
    """Particles and the exact Riemann solution at t_end."""
    input:
        snapshot=f"{SOD}/final.h5",
    output:
        f"{SOD}/sod_profile.csv",
    params:
        table="sod_profile_table",
    log:
        f"{SOD}/sod_profile.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/table.py"


rule sod_l1:
    """L1 errors of rho, vx, P in |x| < 0.4 per resolution (1D) and of the 3D tube."""
    input:
        snapshots=sod_convergence_runs,
    output:
        "results/{scale}/idealized/sod/hydro/sod_l1.csv",
    params:
        table="sod_l1_table",
    log:
        "results/{scale}/idealized/sod/hydro/sod_l1.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/table.py"


rule sedov_profile:
    """Radial profile of the particles and the self-similar solution at t_end."""
    input:
        snapshot=f"{SEDOV}/final.h5",
    output:
        f"{SEDOV}/sedov_profile.csv",
    params:
        table="sedov_profile_table",
    log:
        f"{SEDOV}/sedov_profile.log",
    threads: 1
    resources:
        mem_mb=4000,
        runtime=10,
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/table.py"


rule sedov_radius:
    """Measured and analytic shock radius at every output time."""
    input:
        snapshots=f"{SEDOV}/snapshots",
    output:
        f"{SEDOV}/sedov_radius.csv",
    params:
        table="sedov_radius_table",
    log:
        f"{SEDOV}/sedov_radius.log",
    threads: 1
    resources:
        mem_mb=4000,
        runtime=10,
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/table.py"


rule sedov_energy:
    """Total energy against time, relative to the initial state."""
    input:
        diagnostics=f"{SEDOV}/diagnostics.csv",
    output:
        f"{SEDOV}/sedov_energy.csv",
    params:
        table="sedov_energy_table",
    log:
        f"{SEDOV}/sedov_energy.log",
    threads: 1
    resources:
        mem_mb=4000,
        runtime=10,
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/table.py"


rule mhd_maps:
    """Maps of a 2D MHD run at one output time, rendered from the particles with the SPH kernel
    (mhd_tests.maps_table): density, B^2/2, alpha_B and the divergence error, as HDF5."""
    input:
        snapshots=f"{RUN}/snapshots",
    output:
        f"{RUN}/maps_t{{time}}.h5",
    wildcard_constraints:
        setup="orszag_tang|blast",
        time=r"[0-9]+(\.[0-9]+)?",
    params:
        module="mhd_tests",
        table="maps_table",
        args=lambda wc: {"time": float(wc.time), "pixels": map_entry(wc)["pixels"]},
    log:
        f"{RUN}/maps_t{{time}}.log",
    threads: lambda wc: map_entry(wc)["threads"]
    resources:
        mem_mb=lambda wc: map_entry(wc)["resources"]["mem_mb"],
        runtime=lambda wc: map_entry(wc)["resources"]["runtime"],
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/table.py"


rule shocktube_1b_profile:
    """Particles of shock tube 1b at t_end with the Athena++ solution interpolated to them."""
    input:
        snapshot=f"{SHOCKTUBE_1B}/{{scheme}}{{variant}}/final.h5",
        reference=f"{REFERENCE}/shocktube_1b.h5",
    output:
        f"{SHOCKTUBE_1B}/{{scheme}}{{variant}}/shocktube_1b_profile.csv",
    params:
        module="mhd_tests",
        table="shocktube_1b_profile_table",
    log:
        f"{SHOCKTUBE_1B}/{{scheme}}{{variant}}/shocktube_1b_profile.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/table.py"


rule shocktube_1b_l1:
    """L1 errors of rho, vx and By against the Athena++ reference, one row per scheme."""
    input:
        profiles=scheme_files(f"{SHOCKTUBE_1B}/{{scheme}}/shocktube_1b_profile.csv", MAP_SCHEMES),
    output:
        f"{SHOCKTUBE_1B}/shocktube_1b_l1.csv",
    params:
        module="mhd_tests",
        table="shocktube_1b_l1_table",
    log:
        f"{SHOCKTUBE_1B}/shocktube_1b_l1.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/table.py"


rule evrard_energy:
    """Kinetic, thermal, potential and total energy of the Evrard collapse against time."""
    input:
        diagnostics=f"{EVRARD}/diagnostics.csv",
    output:
        f"{EVRARD}/evrard_energy.csv",
    params:
        module="gravity_tests",
        table="evrard_energy_table",
    log:
        f"{EVRARD}/evrard_energy.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/table.py"


rule zeldovich_growth:
    """Displacement amplitude of the Zel'dovich plane wave per snapshot and linear theory."""
    input:
        snapshots=f"{ZELDOVICH}/snapshots",
    output:
        f"{ZELDOVICH}/zeldovich_growth.csv",
    params:
        module="gravity_tests",
        table="zeldovich_growth_table",
    log:
        f"{ZELDOVICH}/zeldovich_growth.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=5,
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/table.py"


rule claims:
    """The reproduction scorecard (solver/analysis/claims.py): each checkable claim of the
    paper with the paper's value, ours at this scale and the computed verdict."""
    input:
        unpack(claims_inputs),
    output:
        report("results/{scale}/claims.csv", caption="../report/claims.rst",
               category="Scorecard"),
    params:
        module="claims",
        table="claims_table",
    log:
        "results/{scale}/claims.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/solver.yaml"
    script:
        "../scripts/table.py"
