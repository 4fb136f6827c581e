# The ISA-specific kernels: the float products (src/core/gemm) and Adam's float update
# (src/core/adam). Each ISA's file is compiled for that ISA alone (nothing else is, so the
# binary still runs on any x86-64; gemm.cpp picks a kernel from the CPU at run time). Adam's
# copies are compiled without contraction so that every ISA rounds alike. Sets
# ADR_ISA_SOURCES for the including directory; needs ADR_SOURCE_ROOT.
set(ADR_ISA_SOURCES
  ${ADR_SOURCE_ROOT}/src/core/gemm/gemm.cpp
  ${ADR_SOURCE_ROOT}/src/core/gemm/avx2.cpp
  ${ADR_SOURCE_ROOT}/src/core/gemm/avx512.cpp
  ${ADR_SOURCE_ROOT}/src/core/adam/baseline.cpp
  ${ADR_SOURCE_ROOT}/src/core/adam/avx2.cpp
  ${ADR_SOURCE_ROOT}/src/core/adam/avx512.cpp)
set_source_files_properties(${ADR_SOURCE_ROOT}/src/core/gemm/avx2.cpp
                            PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
set_source_files_properties(${ADR_SOURCE_ROOT}/src/core/gemm/avx512.cpp
                            PROPERTIES COMPILE_OPTIONS "-mavx512f;-mfma")
set_source_files_properties(${ADR_SOURCE_ROOT}/src/core/adam/baseline.cpp
                            PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno")
set_source_files_properties(${ADR_SOURCE_ROOT}/src/core/adam/avx2.cpp
                            PROPERTIES COMPILE_OPTIONS "-mavx2;-ffp-contract=off;-fno-math-errno")
set_source_files_properties(${ADR_SOURCE_ROOT}/src/core/adam/avx512.cpp
                            PROPERTIES COMPILE_OPTIONS "-mavx512f;-ffp-contract=off;-fno-math-errno")
