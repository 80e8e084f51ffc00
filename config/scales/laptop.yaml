# laptop (the default): every figure on 2 cores in hours.
# Per run: params (solver parameter file keys; `python -m solver defaults SETUP` lists them),
# threads, resources (mem_mb, runtime in minutes); `levels` are runs beneath the main one
# (path level key~value); `convergence` the resolutions of the L1 study (path resolution~{n}).
idealized:
  sod:
    params: {resolution: 800, t_end: 0.2, output_times: [0.2]}
    threads: 1
    resources: {mem_mb: 1000, runtime: 30}
    convergence: [200, 400, 800, 1600]
    levels:
      dim~3:
        params: {dimension: 3, resolution: 64, tube_width: 12}
        threads: 2
        resources: {mem_mb: 3000, runtime: 60}
  sedov:
    params: {resolution: 64, t_end: 0.05, output_times: [0.0125, 0.025, 0.0375, 0.05]}
    threads: 2
    resources: {mem_mb: 4000, runtime: 120}
  # self-gravity validations (validation_gravity): Evrard collapse; Zel'dovich plane wave
  evrard:
    params: {resolution: 24}
    threads: 2
    resources: {mem_mb: 2000, runtime: 60}
  zeldovich:
    params: {resolution: 32, gas: false, z_caustic: 1.0, z_end: 1.5, softening_fraction: 0.3,
             output_redshifts: [60, 30, 20, 10, 5, 3, 2, 1.5]}
    threads: 2
    resources: {mem_mb: 2000, runtime: 60}
  # idealised MHD tests (Figs 1-4, A1), one run per scheme of the figures (MHD_FIGURES in
  # workflow/rules/common.smk); maps: pixels per side of the rendered maps (rule mhd_maps).
  # Measured (standard scheme, 2 threads): Orszag-Tang 256 x 296 = 75776 particles, 3214 steps,
  # 1.2e8 particle updates, 6 min 49 s wall on a quiet machine (2026-12-17; benchmarks/SPH.md);
  # blast 256 x 296, 781 steps, 3.4e7 updates, 7.4 min wall / 3.7 min CPU on a shared machine at
  # load 4-10 (before the 1.4-2x faster pair loops). Remeasured (2026-12-20, AMD EPYC, the DAG
  # alone on 2 cores): Orszag-Tang 1.22e8 updates, 382-446 s wall, 657-804 s CPU per scheme;
  # blast 3.4e7 updates, 112-123 s wall, 196-198 s CPU (cleaning_speed~signal 142-147 s,
  # 244-249 s). runtime has ample headroom.
  orszag_tang:
    params: {resolution: 256, t_end: 1.0, output_times: [0.5, 1.0]}
    threads: 2
    resources: {mem_mb: 2000, runtime: 90}
    maps: {pixels: 512, resources: {mem_mb: 2000, runtime: 10}}
    # the sigma sweep's five runs (config `sweep`) at half the resolution of Fig. 1: 1/8 of the
    # updates, one thread each so that two run side by side (benchmarks/SPH.md, "The sigma
    # sweep's Orszag-Tang runs at 128")
    sweep: {params: {resolution: 128}, threads: 1, resources: {mem_mb: 1000, runtime: 30}}
  blast:
    params: {resolution: 256, t_end: 0.03, output_times: [0.02, 0.03]}
    threads: 2
    resources: {mem_mb: 2000, runtime: 30}
    maps: {pixels: 512, resources: {mem_mb: 2000, runtime: 10}}
  shocktube_1b:
    params: {resolution: 2000, t_end: 0.03, output_times: [0.03]}
    threads: 1
    resources: {mem_mb: 1000, runtime: 10}

# the zoom ICs (workflow/rules/ics.smk): the paper's procedure (8 and 4 r200, 8x and 64x lower
# masses; `high` 512x) on a 32^3 parent in a 100 Mpc/h sphere: parent particles of 3.1e12 Msun,
# the finest 4.0e10 (DM) + 8.1e9 (gas) at `standard` (effective 128^3), 5.0e9 + 1.0e9 at `high`
# (effective 256^3). Gravity: the cosmological defaults (TreePM, 64^3 mesh, relative criterion).
# The selection run refines the parent 2x within 0.6 and 4x within 0.5 of its radius (164,648
# particles, the finest 4.8e10 Msun). The masks are the parent cells of the particles within 8
# and 4 r200, undilated, as in the paper (sec. 4: the particles within those radii are
# replaced); a cell's dilation nearly tripled them (806 / 607 cells against 307 / 208) and the
# cluster runs' cost with them, while the undilated zoom is clean to 4 r200 (benchmarks/ICS.md,
# "Undilated laptop masks", with the history of the laptop zoom's measurements).
# Measured (2026-12-21, ee3196a, AMD EPYC, 2 threads): selection run 12.2 min wall (a fresh
# clone, compilation included); candidate 0: M200 = 1.386e14, 2,901 particles within r200;
# its DM-only check (31,053 particles) 127 s on the solver's clock, ends at M200 = 1.468e14
# (-2.1% of the target), r200 = 1068 kpc, no low-resolution particle within 4 r200 (0.19% of
# the mass within 5 r200). Remeasured (2026-12-22, 544e51d, a fresh clone's make reproduce in a
# fast hour of this machine): selection run 362 s wall / 638 s CPU, the check 62 s / 77 s, the
# same halos.
zoom:
  ics: {box_mpc_h: 100.0, n_parent: 32, seed: 6, z_start: 60.0, target_m200_msun: 1.5e+14,
        refine_r200: [8, 4], factors: {standard: [2, 4], high: [2, 8]}, search_radius: 0.5,
        softening_fraction: 0.025, B_comoving_gauss: 1.0e-11,
        select_factors: [2, 4], select_radii: [0.6, 0.5],
        candidates: 3, m200_tolerance: 0.1, clean_r200: 3.0,
        mask_dilation: 0, merge_radius: 1.0}
  job: {threads: 2, resources: {mem_mb: 4000, runtime: 20}}
  parent:
    params: {}
    threads: 2
    resources: {mem_mb: 2000, runtime: 120}
  check:
    params: {}
    threads: 2
    resources: {mem_mb: 4000, runtime: 240}

# the cluster runs (workflow/rules/cosmo.smk): outputs z = 3 to 0 in 40 steps of log10(1 + z).
# Measured (2026-12-21, a fresh clone's make reproduce, AMD EPYC, 2 threads): standard (44,365
# particles) 2.78e7 updates, 205-262 s wall, 357-464 s CPU, M200 at z = 0 1.466-1.493e14 Msun
# in the six schemes; high (230,733) 2.156e8 updates, 2,090 s wall / 3,906 s CPU (PM05 cleaned)
# and 3,199 / 5,854 (Cleaned), M200 2.6-2.8% below the standard runs'. Remeasured (2026-12-22,
# 544e51d, a fresh clone's make reproduce, the whole DAG 109 minutes in a fast hour): standard
# 153-168 s wall, 250-306 s CPU; high 1,584 / 2,978 (PM05 cleaned) and 1,542 / 2,868 (Cleaned);
# the same halos (benchmarks/GRAVITY.md, "The laptop DAG from a fresh clone in one go"). The earlier
# measurements (dilated masks, older code): benchmarks/GRAVITY.md, "The laptop DAG with
# undilated masks".
cosmo:
  z_outputs: 3.0
  n_outputs: 40
  params: {}
  resolutions:
    standard: {threads: 2, resources: {mem_mb: 4000, runtime: 600}}
    high: {threads: 2, resources: {mem_mb: 4000, runtime: 1440}}
  analysis: {mem_mb: 4000, runtime: 30}
  slices: {pixels: 256, width_kpc: 4000.0}
  emission: {pixels: 256, width_kpc: 2900.0}
