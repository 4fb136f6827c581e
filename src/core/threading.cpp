#include "adr_imitation/core/threading.h"

#include <omp.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <Eigen/Core>

namespace adr_imitation::core {

namespace {
void flush_denormals() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}
}  // namespace

void configure_threads(int threads) {
  Eigen::setNbThreads(threads);
  flush_denormals();
#pragma omp parallel num_threads(threads)
  flush_denormals();
}

}  // namespace adr_imitation::core
