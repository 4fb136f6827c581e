// Adam's float update compiled for avx512 (cmake/isa_sources.cmake sets the flags).
#define ADR_ADAM_UPDATE adam_update_avx512
#include "adam_update.inc"
