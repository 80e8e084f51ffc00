# paper: the paper's resolution, for a cluster.
# Per run: params (solver parameter file keys; `python -m solver defaults SETUP` lists them),
# threads, resources (mem_mb, runtime in minutes); `levels` are runs beneath the main one
# (path level key~value); `convergence` the resolutions of the L1 study (path resolution~{n}).
idealized:
  sod:
    params: {resolution: 1600, t_end: 0.2, output_times: [0.2]}
    threads: 1
    resources: {mem_mb: 2000, runtime: 120}
    convergence: [400, 800, 1600, 3200]
    levels:
      dim~3:
        params: {dimension: 3, resolution: 128, tube_width: 12}
        threads: 16
        resources: {mem_mb: 8000, runtime: 240}
  sedov:
    params: {resolution: 128, t_end: 0.05, output_times: [0.0125, 0.025, 0.0375, 0.05]}
    threads: 16
    resources: {mem_mb: 16000, runtime: 720}
  # self-gravity validations (validation_gravity): Evrard collapse; Zel'dovich plane wave
  evrard:
    params: {resolution: 40}
    threads: 16
    resources: {mem_mb: 4000, runtime: 240}
  zeldovich:
    params: {resolution: 64, gas: false, z_caustic: 1.0, z_end: 1.5, softening_fraction: 0.3,
             output_redshifts: [60, 30, 20, 10, 5, 3, 2, 1.5]}
    threads: 16
    resources: {mem_mb: 8000, runtime: 240}
  # idealised MHD tests (Figs 1-4, A1) at the paper's resolution (sec. 3: 1024 x 1180 and
  # 512 x 590 particles; the exact hexagonal lattice gives 1024 x 1182 and 512 x 592), one run
  # per scheme of the figures; maps: pixels per side of the rendered maps (rule mhd_maps).
  # Cost extrapolated from the laptop runs (particles x steps, ~7 CPU microseconds per particle
  # update): Orszag-Tang 1024 ~ 64 x 1.2e8 updates ~ 15-20 CPU hours; blast 512 ~ 8 x 3.4e7
  # updates ~ 0.5 CPU hours; shock tube 4000 ~ 5e6 updates, a minute.
  orszag_tang:
    params: {resolution: 1024, t_end: 1.0, output_times: [0.5, 1.0]}
    threads: 16
    resources: {mem_mb: 8000, runtime: 600}
    maps: {pixels: 1024, threads: 4, resources: {mem_mb: 8000, runtime: 30}}
  blast:
    params: {resolution: 512, t_end: 0.03, output_times: [0.02, 0.03]}
    threads: 16
    resources: {mem_mb: 4000, runtime: 120}
    maps: {pixels: 1024, threads: 4, resources: {mem_mb: 4000, runtime: 30}}
  shocktube_1b:
    params: {resolution: 4000, t_end: 0.03, output_times: [0.03]}
    threads: 1
    resources: {mem_mb: 2000, runtime: 30}

# the zoom ICs (workflow/rules/ics.smk): the paper's (sec. 4): a 256^3 parent in a 200 Mpc/h
# sphere gives its masses exactly (8x: 5.97e9 Msun; 64x: 6.2e8 DM + 1.26e8 gas; `high`, 512x:
# 7.8e7 + 1.6e7), and softening 0.0229 of the spacing its 6.2 kpc at `standard`
zoom:
  ics: {box_mpc_h: 200.0, n_parent: 256, seed: 1, z_start: 60.0, target_m200_msun: 1.5e+14,
        refine_r200: [8, 4], factors: {standard: [2, 4], high: [2, 8]}, search_radius: 0.5,
        softening_fraction: 0.0229, B_comoving_gauss: 1.0e-11,
        select_factors: [], select_radii: [], candidates: 3,
        m200_tolerance: 0.1, clean_r200: 3.0,
        mask_dilation: 1, merge_radius: 1.0}
  job: {threads: 8, resources: {mem_mb: 64000, runtime: 240}}
  parent:
    params: {pm_mesh: 256}
    threads: 32
    resources: {mem_mb: 32000, runtime: 2880}
  check:
    params: {pm_mesh: 256}
    threads: 32
    resources: {mem_mb: 64000, runtime: 2880}

# the cluster runs (workflow/rules/cosmo.smk): outputs z = 3 to 0 in 40 steps of log10(1 + z)
cosmo:
  z_outputs: 3.0
  n_outputs: 40
  params: {pm_mesh: 256}
  resolutions:
    standard: {threads: 32, resources: {mem_mb: 32000, runtime: 4320}}
    high: {threads: 64, resources: {mem_mb: 128000, runtime: 10080}}
  analysis: {mem_mb: 32000, runtime: 120}
  slices: {pixels: 256, width_kpc: 4000.0}
  emission: {pixels: 256, width_kpc: 2900.0}
