# swimopt: the whole study of Tokić & Yue (2012). `swimopt run --profile paper` (= `make figures`)
# runs it with the paper's settings; `quick` is the same study shrunk to about a minute on
# 2 cores; `test` runs in seconds. Every field, its unit and default: README, "pipeline.yaml".

# The stage kinds of the study; the DAG comes from the inputs each instance declares.
pipeline: [sweep, merge, front, alternatives, nsga2, sensitivity, allometry, similarity,
           fig2, fig3, fig4, fig5, figs12, figs4, figs6, figs8, figs9,
           figures_readme, report]

# Model constants (Appendix A(a), ESM S.5, S.11, S.12; MODEL.md). Keys are the paper's symbols.
model:
  rho: 1000.0          # density of water and body [kg/m^3]
  nu: 1.0e-6           # kinematic viscosity [m^2/s]
  F0: 150000.0         # isometric stress of red muscle [N/m^2]
  v_max: 5.0           # maximum contraction velocity [fibre lengths/s]
  E: 100000.0          # aggregate Young's modulus [N/m^2]
  nu_b: 10000.0        # visco-elastic coefficient [Pa s] (C9)
  mu0: 0.1             # muscle fraction of the cross-section [-]
  G: 4.0               # Hill curvature constant [-] (S.12)
  Ps_coeff: 0.1327     # standard metabolic rate P_s = Ps_coeff m^Ps_exponent [W]
  Ps_exponent: 0.8     # [-]
  g: 9.81              # gravity in COT [m/s^2] (eq. 8)
  alpha: 35.0          # decay rate of the corrective function [-] (S.5)
  lambda_b_over_L: 1.0 # body wavelength [L]
  N: 50                # order of the Fourier-Chebyshev expansion (S.3)
  Re_cr: 500000.0      # critical Reynolds number of the drag law (S.11)
  Nt: 64               # time samples per period (C15)
  d0_fraction: 0.025   # minimum height d0 = d0_fraction D (1 - exp(-d0_decay x/L)) (S.10)
  d0_decay: 20.0       # [-]
  hT_units: L          # tail-amplitude variable in body lengths (L) or metres (m) (C2)
  bc_correction: true  # boundary-condition correction of ESM 1.2.1 (C12)
  correction_constants: mid   # mid | nose (C12)
  root_choice: smallest_admissible   # smallest_admissible | largest_admissible | smallest_upward (C14)

# The optimisation box (MODEL.md C19): [lower, upper].
bounds:
  log10_Re: [2.0, 8.5]
  hT_over_L: [0.002, 0.4]
  R0: [-1.5, 1.5]
  R1: [-1.5, 1.5]
  D_over_L: [0.01, 0.5]
  B_over_L: [0.01, 0.5]
  C0: [-1.5, 1.5]
  C1: [-1.5, 1.5]
  C2: [-1.5, 1.5]

# Body masses m = 10^(log10_a + b) [kg] for every log10_a and b = b_from ..= b_to: the paper's 40.
# A non-empty `list` [kg] replaces the generator.
masses:
  log10_a: [0.0, 0.25, 0.5, 0.75]
  b_from: -3
  b_to: 6
  list: []

# One MO-CMA-ES run per (mass, seed); the runs of a mass are merged (ESM 1.3.1).
seeds: [1, 2, 3, 4]

# The sweep's optimiser (ESM 1.3).
optimiser:
  algorithm: mo-cma-es
  population: 500          # mu = lambda
  generations: 500
  sigma0: 0.3              # initial step size, normalised coordinates (box -> [0,1]^9)
  success_rule: population # population | individual
  covariance_update: paper  # paper | deap_shark: the c_cov factor of Igel et al. 2007 or DEAP/Shark's
  reference_point:         # hypervolume reference point (minimised [-U~, COT~])
    policy: nadir_margin   # nadir_margin | fixed
    margin: 0.1
    point: [0.0, 10.0]

stages:
  sweep:
    log_every: 1
    sample_generations: [1, 10, 50, 100, 250, 500]   # population samples for Fig. S8
  merge:
    dedupe: true
  front:
    feasibility_tolerance: 0.0
  alternatives:
    objectives: [C_P_M, C_P_T, U, COT]
    population: 0          # λ of the polish and the first independent run; 0 = 4 + floor(3 ln n)
    generations: 500       # most generations of one run
    warm_sigma0: 0.05      # σ0 of the polish started from Π's best member for the objective
    sigma0: 0.3            # σ0 of the independent runs from feasible random starts
    restart_rule: ipop     # ipop | bipop: how the independent runs restart
    budget: 35000          # evaluations of the independent runs per objective (restarts until spent)
    restarts: 10           # most restarts after the first independent run
    start_attempts: 10000  # evaluations allowed to find a feasible random start (one point)
    box_penalty: 1.0       # α of the squared distance outside the box (normalised), all runs here
  nsga2:                   # the paper ran 10 000 x 500; why 10 000 x 200 here: docs/report.md
    masses: [0.01, 1.0, 100.0]
    population: 10000
    generations: 200
    crossover_prob: 0.9
    crossover_eta: 20.0
    mutation_eta: 20.0
  sensitivity:             # ESM 1.3.1: CMA-ES over a subset, the other variables at Π's optimum
    masses: [0.01, 1.0, 100.0]
    subsets:
      kinematics: [log10_Re, hT_over_L]
      motion: [log10_Re, hT_over_L, R0, R1]                # the motion variables of ESM 1.2
      shape: [D_over_L, B_over_L, C0, C1, C2]              # the shape variables of ESM 1.1
    objectives: [U, COT]
    population: 0          # 0 = CMA-ES default 4 + floor(3 ln n) of the subset
    generations: 300
    sigma0: 0.3
    restarts: 3            # runs after the first, from new feasible random starts, λ doubled
    start_attempts: 10000
  allometry:
    Re_cr: 500000.0
    rt_rule: below_re_cr
    rt_margin: 0.02       # R_T: optima pinned within 2 % below Re_cr (docs/report.md, rule 2)
    confidence: 0.95
  similarity:
    species: []            # empty = every outline in data/
    kinematics_weight: 0.0
    samples: 200
  convergence:             # the convergence study: kinds convergence_run, convergence,
                           # figs_convergence, run by the `convergence` profile only
    masses: [0.01, 1.0, 100.0]   # [kg], need not be in `masses`
    settings: [[125, 500], [250, 500], [500, 500], [1000, 500],    # [n_pop, n_gen]
               [500, 125], [500, 250], [500, 1000], [1000, 1000]]
    seeds: [1, 2, 3, 4, 5, 6, 7, 8]   # every setting is run with each
    seed_counts: [1, 2, 4, 8]         # the first k seeds' fronts merged
    paper_setting: [500, 500, 4]      # [n_pop, n_gen, seeds] compared with the largest

figures:
  out_dir: figures
  width_px: 2400
  height_px: 1600
  fig2: {m_range: [1.0e-3, 1.0e6]}
  fig3: {masses: [0.01, 1.0, 100.0, 10000.0], shapes_per_mass: 5}
  fig4: {masses: [0.01, 1.0, 100.0, 10000.0], shapes_per_mass: 5}
  fig5: {species: []}
  figs12: {m_range: [1.0e-3, 1.0e6]}
  figs4: {orders: [5, 10, 20, 30, 40, 50, 60], mass: 1.0}
  figs6: {mass: 1.0}
  figs8: {mass: 1.0}
  figs9: {re_range: [1.0e2, 1.0e9]}

executor:
  kind: local              # local | slurm (README, "Running on a cluster")
  jobs: 0                  # 0 = the number of cores
  partition: ""            # slurm: sbatch --partition; "" = the cluster's default
  array_limit: 0           # slurm: most array tasks running at once; 0 = no limit
  time: ""                 # slurm: wall time per job, HH:MM:SS; "" = the partition's default
  cpus_per_task: 0         # slurm: CPUs per job (a sweep evaluates on them); 0 = the cluster's default

profiles:
  # The paper's settings: the base config above, unchanged.
  paper: {}
  # The same study, shrunk to about a minute on 2 cores; its figures go to figures/quick/ so
  # that the paper's (figures/) are not overwritten.
  quick:
    masses: {log10_a: [0.0], b_from: -3, b_to: 4}
    figures: {out_dir: figures/quick}
    seeds: [1, 2, 3]
    optimiser: {population: 400, generations: 400}
    stages:
      sweep: {sample_generations: [1, 10, 50, 100, 200, 400]}
      alternatives: {generations: 40, budget: 2800}
      nsga2: {population: 400, generations: 400}
      sensitivity: {generations: 100, restarts: 1}
  # The convergence study (ESM 1.3.1) alone: `stages.convergence` above (63 million
  # evaluations, about 1.3 times the paper profile); figures/convergence/.
  convergence:
    pipeline: [convergence_run, convergence, figs_convergence, figures_readme]
    figures: {out_dir: figures/convergence}
  # Seconds: for the test suite. Its figures go to figures/test/ (git-ignored), never over the
  # paper's.
  test:
    masses: {list: [0.01, 1.0]}
    seeds: [1]
    optimiser: {population: 8, generations: 4}
    stages:
      sweep: {sample_generations: [1, 4]}
      alternatives: {generations: 4, budget: 240}
      nsga2: {masses: [1.0], population: 8, generations: 4}
      sensitivity: {masses: [1.0], generations: 4, restarts: 0}
      similarity: {samples: 20}
    figures:
      out_dir: figures/test
      fig3: {masses: [0.01, 1.0]}
      fig4: {masses: [0.01, 1.0], shapes_per_mass: 2}
