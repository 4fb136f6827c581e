// Adam's float update compiled for any x86-64 (the build's baseline).
#define ADR_ADAM_UPDATE adam_update_baseline
#include "adam_update.inc"
