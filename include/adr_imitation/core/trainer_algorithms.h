// The registry of training algorithms: one line per algorithm, and the only list of them. The
// Algorithm enum (core/trainer_config.h), algorithm_name(), parse_algorithm() (and with it the
// "algorithm:" key of a training config), algorithm_names(), uses_density_models(), the usage
// texts that name the algorithms and the trainer's dispatch (src/core/training/) all read it.
//
//   ADR_TRAINER_ALGORITHM(enumerator, name, instance)
//
// `enumerator` becomes Algorithm::enumerator; `name` is the algorithm's spelling in configs, on
// command lines and in model files; `instance` names the function, defined in the algorithm's
// file src/core/training/algorithm_<family>.cpp, that returns its training::TrainingAlgorithm
// (src/core/training/training_run.h). The lines' order is the enum's and every list's.
//
// No include guard: every use defines ADR_TRAINER_ALGORITHM, includes this file and undefines it.

// clang-format off
// two VAEs (the expert one with ADE) and the density weighted regression
ADR_TRAINER_ALGORITHM(kAdr, "adr", adr_algorithm)
// ablation: the expert VAE is trained by its ELBO only (lambda_adv = 0)
ADR_TRAINER_ALGORITHM(kAdrNoAde, "adr_no_ade", adr_no_ade_algorithm)
// behaviour cloning on the demonstrations only
ADR_TRAINER_ALGORITHM(kBcDemo, "bc_demo", bc_demo_algorithm)
// behaviour cloning on demonstrations and auxiliary data
ADR_TRAINER_ALGORITHM(kBcAll, "bc_all", bc_all_algorithm)
// behaviour cloning on the top fraction of episodes by return (top_fraction)
ADR_TRAINER_ALGORITHM(kBcTop, "bc_top", bc_top_algorithm)
// discriminator-weighted BC (core/dwbc.h), a reward-free peer of ADR
ADR_TRAINER_ALGORITHM(kDwbc, "dwbc", dwbc_algorithm)
// DemoDICE (core/demodice.h), a reward-free peer of ADR from the DICE family
ADR_TRAINER_ALGORITHM(kDemoDice, "demodice", demodice_algorithm)
// clang-format on
