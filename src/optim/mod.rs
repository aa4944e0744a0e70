//! Optimisers (MO-CMA-ES, CMA-ES, NSGA-II) and Pareto utilities.
