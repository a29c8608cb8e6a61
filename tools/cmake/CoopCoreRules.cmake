# Compile rules of the core (docs/architecture.md). Applied to coop_core and to the audit's
# deliberately bad translation unit, so the audit sees the same compiler settings.
function(coop_apply_core_rules target)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti -fno-threadsafe-statics>
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Werror)
  # Eigen asserts (at run time, in every build) that it never allocates in the core.
  target_compile_definitions(${target} PRIVATE EIGEN_NO_MALLOC EIGEN_MPL2_ONLY)
endfunction()
