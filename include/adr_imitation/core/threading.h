// Thread and floating-point setup of the training hot loops.
#pragma once

namespace adr_imitation::core {

/// Sets the number of threads of the batched products (core/thread_pool.h) and turns on
/// flush-to-zero and denormals-are-zero in the calling thread and in every pool worker. Tiny
/// gradients (the ADE coefficient sigmoid'(e) * e of low-density samples) otherwise produce
/// denormal floats that slow every product they enter by an order of magnitude.
void configure_threads(int threads);

/// Turns on flush-to-zero and denormals-are-zero in the calling thread only (for a thread the
/// trainer starts itself).
void flush_denormals_in_this_thread();

}  // namespace adr_imitation::core
