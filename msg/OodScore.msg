# Out-of-distribution monitor of the policy server, one per evaluation.
Header header               # stamp of the observation that was scored
float64 log_density         # log P*(pi(s)|s) under the model's expert VAE (higher = more familiar)
float64 state_support       # 0 inside the training data's observation range; else the largest
                            # distance outside it in standard deviations
float64 threshold           # log_density below this is out of distribution (NaN: never flagged)
bool out_of_distribution
