# ci: the whole DAG in a few minutes on 2 cores (checks the machinery, not the physics).
# Every run has 1 thread: snakemake runs two at once, and these small runs lose more to numba
# thread synchronisation than they gain (measured: Orszag-Tang 64 on a loaded machine took 21 s
# with 1 thread and 116 s with 2).
# Per run: params (solver parameter file keys; `python -m solver defaults SETUP` lists them),
# threads, resources (mem_mb, runtime in minutes); `levels` are runs beneath the main one
# (path level key~value); `convergence` the resolutions of the L1 study (path resolution~{n}).
idealized:
  sod:
    params: {resolution: 200, t_end: 0.2, output_times: [0.2]}
    threads: 1
    resources: {mem_mb: 1000, runtime: 5}
    convergence: [100, 200, 400]
    levels:
      dim~3:
        params: {dimension: 3, resolution: 24, tube_width: 12}
        threads: 1
        resources: {mem_mb: 1500, runtime: 10}
  sedov:
    params: {resolution: 24, t_end: 0.05, output_times: [0.0125, 0.025, 0.0375, 0.05]}
    threads: 1
    resources: {mem_mb: 1500, runtime: 10}
  # self-gravity validations (validation_gravity): Evrard collapse; Zel'dovich plane wave
  evrard:
    params: {resolution: 12}
    threads: 1
    resources: {mem_mb: 1000, runtime: 10}
  zeldovich:
    params: {resolution: 16, gas: false, z_caustic: 1.0, z_end: 1.5, softening_fraction: 0.3,
             output_redshifts: [60, 30, 20, 10, 5, 3, 2, 1.5]}
    threads: 1
    resources: {mem_mb: 1000, runtime: 10}
  # idealised MHD tests (Figs 1-4, A1), one run per scheme of the figures (MHD_FIGURES in
  # workflow/rules/common.smk); maps: pixels per side of the rendered maps (rule mhd_maps)
  orszag_tang:
    params: {resolution: 64, t_end: 1.0, output_times: [0.5, 1.0]}
    threads: 1
    resources: {mem_mb: 1000, runtime: 5}
    maps: {pixels: 128, resources: {mem_mb: 1000, runtime: 5}}
  blast:
    params: {resolution: 64, t_end: 0.03, output_times: [0.02, 0.03]}
    threads: 1
    resources: {mem_mb: 1000, runtime: 5}
    maps: {pixels: 128, resources: {mem_mb: 1000, runtime: 5}}
  shocktube_1b:
    params: {resolution: 250, t_end: 0.03, output_times: [0.03]}
    threads: 1
    resources: {mem_mb: 1000, runtime: 5}

# the zoom ICs (workflow/rules/ics.smk): a small parent, refined 2x within 0.6 of its radius for
# the selection, and one refinement level, enough to run the chain selection -> run -> candidates
# -> zoom -> check in a few minutes, with the default steps (ci's own 5x longer ones, with the
# former full-acceleration leapfrog, expanded a uniform sphere 1.6% too little by z = 0). The
# mask is the parent cells of the particles within 8 r200 (the paper's outer radius),
# undilated: ci's parent cells are 2.9 Mpc, and a cell's dilation of the 3 r200 region made 257
# cells (114 here), so the high runs took 8.5 min instead of about 4.
# Measured (2026-12-20, the splice's power-keeping weights, solver/ics/grf.py): the parent's
# halo nearest the target M200 = 2.01e13 (201 particles); candidate 0's DM-only zoom M200 =
# 2.09e13 (+4.7%; the 200-particle halo's M200 scatters by 10-20% under any small change,
# benchmarks/GRAVITY.md); the high zoom run DM only 1.58e13 (-25%, centre 0.47 r200 away,
# M(<2 Mpc) -1.6%). Before those weights (2026-12-18): 1.99e13, 2.13e13; the standard runs
# 2.12e13-2.13e13, the two high ones 1.59e13-1.60e13 (25% lighter, centre 0.18 r200 away).
# After the single gravity evaluation per synchronisation point (2026-12-20, the CI's DAG):
# check 1.86e13 (-6.8%), the six standard runs 1.87e13-1.93e13, the two high ones 15-16%
# lighter, centres 0.39-0.40 r200 away. The cause is a major merger at z = 0
# (benchmarks/ICS.md): the standard halo doubles its M200 between z = 0.19 and 0, when the high
# one is 38% the heavier; at z = 0 the standard holds 2-3 cores of 2-4e12 Msun. M(<2 Mpc)
# agrees to 1.6-6%, so the 5% of issue 15 is no test at this scale. As in the paper, `high` refines further only an
# inner region (3 r200 here; standard's [2, 2] adds no level there). merge_radius stays 1 (no
# merging): 0.7 biased the force on the finest particles by 1.1e-4 (above the 1e-4 bound), and
# at 0.9 (bias 1.4e-5) candidate 0's check ended at +12.2%, outside the tolerance
# (benchmarks/GRAVITY.md)
zoom:
  ics: {box_mpc_h: 48.0, n_parent: 24, seed: 1, z_start: 60.0, target_m200_msun: 2.0e+13,
        refine_r200: [8, 3], factors: {standard: [2, 2], high: [2, 4]}, search_radius: 0.5,
        softening_fraction: 0.025, B_comoving_gauss: 1.0e-11,
        select_factors: [2], select_radii: [0.6], candidates: 3,
        m200_tolerance: 0.1, clean_r200: 3.0,
        mask_dilation: 0, merge_radius: 1.0}
  job: {threads: 1, resources: {mem_mb: 2000, runtime: 5}}
  parent:
    params: {}
    threads: 1
    resources: {mem_mb: 1000, runtime: 10}
  check:
    params: {}
    threads: 1
    resources: {mem_mb: 1000, runtime: 10}

# the cluster runs (workflow/rules/cosmo.smk): every scheme of the paper on the ci zoom, with
# the default steps (measured in the ci DAG, 2 jobs on 2 cores, 2026-12-18: a standard run
# 90-94 s, a high one 250-253 s, the selection run 187 s, the check 66 s; before the exact
# Hubble-flow drift 117-136, 302-317, 285 and 89 s)
cosmo:
  z_outputs: 3.0
  n_outputs: 8
  params: {}
  resolutions:
    standard: {threads: 1, resources: {mem_mb: 1000, runtime: 20}}
    high: {threads: 1, resources: {mem_mb: 1000, runtime: 30}}
  analysis: {mem_mb: 1000, runtime: 5}
  slices: {pixels: 64, width_kpc: 3000.0}
  emission: {pixels: 64, width_kpc: 2900.0}
