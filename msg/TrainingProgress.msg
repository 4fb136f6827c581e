# Progress of the trainer node, published on ~progress at a steady rate (~progress_rate Hz),
# also while idle. Plot e.g. loss_values[0] or fraction with rqt_plot / rostopic echo.
Header header
string state             # idle, ingesting, training, saving, succeeded, failed, cancelled
string phase             # vae_suboptimal, vae_expert, vae_validation, weights, demodice, policy ("" outside training)
int64 step               # step of the current phase
int64 total              # steps of the current phase
float64 fraction         # step / total (0..1)
string[] loss_names      # latest losses of the phase (elbo, reconstruction, kl, ade, loss, ...)
float64[] loss_values
float64 elapsed          # seconds since the running request started
float64 eta              # estimated seconds left in the current phase (NaN when unknown)
bool has_weight_statistics  # true once the weights phase has run
float64 weight_mean
float64 weight_std       # NaN until the job ends
float64 weight_min       # NaN until the job ends
float64 weight_max       # NaN until the job ends
float64 weight_separation_auc  # P(w(demo) > w(suboptimal)); 1 = perfect separation
string output_path       # model file of the running (or last) request
string message           # result of the last request ("" while running)
