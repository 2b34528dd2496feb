# INTERFACE target carrying code-generation flags of the isoray libraries;
# the library targets link it privately.
#
# Both libraries are built with -fPIC (they can be linked into shared
# objects). With -fPIC, GCC treats every function with external linkage
# that is not declared inline as replaceable at dynamic link time and never
# inlines it, not even into a caller in the same file (solve_cubic's
# evaluate and derivative, region_at, the trilinear helpers). isoray does
# not rely on interposition; Clang assumes this by default. Inlining left
# every mesh bit-identical: the x86-64 baseline the libraries are built for
# has no FMA, so there is no contraction for it to create.
add_library(isoray_codegen INTERFACE)
target_compile_options(isoray_codegen INTERFACE
  $<$<CXX_COMPILER_ID:GNU>:-fno-semantic-interposition>)
install(TARGETS isoray_codegen EXPORT isorayCoreTargets)
