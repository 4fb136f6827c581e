// ADR (adr) and its ablation without ADE (adr_no_ade): the two density models, the weights of
// their ratio and the weighted regression of the policy on every sample.
#include "training_run.h"

namespace adr_imitation::core::training {
namespace {

class Adr : public TrainingAlgorithm {
 public:
  /// `ade`: the expert models (P*, P*_v) take an ADE step per step (adversarial_weight > 0).
  explicit Adr(bool ade) : ade_(ade) {}

  bool needs_density_models() const override { return true; }

  bool train_weights(TrainingRun& run) const override {
    const bool adversarial = ade_ && run.config.adversarial_weight > 0.0;
    return train_density_models(run, adversarial) && train_validation_vae(run, adversarial) &&
           compute_weights(run);
  }

  // the stable modes regress on the weights of the weights phase; the reference modes
  // recompute the density ratio on every batch
  bool train_policy(TrainingRun& run) const override {
    const TrainerConfig& config = run.config;
    if (!is_stable(config.weight_mode))
      return regress_policy(run, RegressionWeights::kDensityRatioPerBatch);
    return regress_policy(run, config.weighted_sampling ? RegressionWeights::kSampleWeightsSampling
                                                        : RegressionWeights::kSampleWeightsInLoss);
  }

 private:
  bool ade_;
};

}  // namespace

const TrainingAlgorithm& adr_algorithm() {
  static const Adr algorithm(true);
  return algorithm;
}

const TrainingAlgorithm& adr_no_ade_algorithm() {
  static const Adr algorithm(false);
  return algorithm;
}

}  // namespace adr_imitation::core::training
