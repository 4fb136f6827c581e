#include "adr_imitation/core/threading.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <Eigen/Core>

#include "adr_imitation/core/thread_pool.h"

namespace adr_imitation::core {

void configure_threads(int threads) {
  // Eigen's own products stay on the calling thread; the product pool parallelises them
  Eigen::setNbThreads(1);
  resize_product_pool(threads);
  flush_denormals_in_this_thread();
}

void flush_denormals_in_this_thread() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

}  // namespace adr_imitation::core
