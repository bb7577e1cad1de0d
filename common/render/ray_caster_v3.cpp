// The ray loop for x86-64-v3 CPUs (cpu_variant.h): ray_caster.cpp itself,
// compiled again with VRC_RAY_V3.
#if defined(__x86_64__)
#define VRC_RAY_V3 1
#include "ray_caster.cpp"
#endif
