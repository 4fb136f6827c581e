# The float products' kernels (src/core/gemm): each ISA's file is compiled for that ISA alone
# (nothing else is, so the binary still runs on any x86-64; gemm.cpp picks a kernel from the
# CPU at run time). Sets ADR_GEMM_SOURCES for the including directory; needs ADR_SOURCE_ROOT.
set(ADR_GEMM_SOURCES
  ${ADR_SOURCE_ROOT}/src/core/gemm/gemm.cpp
  ${ADR_SOURCE_ROOT}/src/core/gemm/avx2.cpp
  ${ADR_SOURCE_ROOT}/src/core/gemm/avx512.cpp)
set_source_files_properties(${ADR_SOURCE_ROOT}/src/core/gemm/avx2.cpp
                            PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
set_source_files_properties(${ADR_SOURCE_ROOT}/src/core/gemm/avx512.cpp
                            PROPERTIES COMPILE_OPTIONS "-mavx512f;-mfma")
