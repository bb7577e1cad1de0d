#include "common/render/cpu_variant.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <cstdlib>
#include <cstring>

#if defined(__x86_64__) && defined(__GNUC__)
#include <cpuid.h>
#endif

namespace vrc {

const char* cpu_variant_name(CpuVariant v) { return v == CpuVariant::X86_64_V3 ? "x86-64-v3" : "baseline"; }

namespace {
#if defined(__x86_64__) && defined(__GNUC__)
// What the x86-64-v3 build is compiled for (VRC_TARGET in ray_caster.cpp:
// AVX2, BMI1/2, F16C, LZCNT, MOVBE, POPCNT), read from CPUID, and the OS
// saving the AVX registers (XCR0). By bit, not __builtin_cpu_supports("x86-64-v3"),
// which clang 14 does not know.
bool cpu_runs_v3() {
  unsigned a, b, c, d;
  if (!__get_cpuid(1, &a, &b, &c, &d)) return false;
  const bool osxsave = c & (1u << 27), avx = c & (1u << 28), f16c = c & (1u << 29), movbe = c & (1u << 22),
             popcnt = c & (1u << 23);
  if (!(osxsave && avx && f16c && movbe && popcnt)) return false;
  unsigned xcr0_lo, xcr0_hi;
  __asm__("xgetbv" : "=a"(xcr0_lo), "=d"(xcr0_hi) : "c"(0));
  if ((xcr0_lo & 0x6u) != 0x6u) return false;  // XMM and YMM state
  if (!__get_cpuid_count(7, 0, &a, &b, &c, &d)) return false;
  const bool bmi1 = b & (1u << 3), avx2 = b & (1u << 5), bmi2 = b & (1u << 8);
  if (!(bmi1 && avx2 && bmi2)) return false;
  if (!__get_cpuid(0x80000001u, &a, &b, &c, &d)) return false;
  return c & (1u << 5);  // LZCNT
}
#endif
}  // namespace

bool cpu_supports(CpuVariant v) {
  if (v == CpuVariant::Baseline) return true;
#if defined(__x86_64__) && defined(__GNUC__)
  static const bool v3 = cpu_runs_v3();
  return v3;
#else
  return false;
#endif
}

CpuChoice choose_cpu_variant(const char* env, bool v3_supported) {
  const CpuVariant best = v3_supported ? CpuVariant::X86_64_V3 : CpuVariant::Baseline;
  if (env == nullptr || *env == '\0' || std::strcmp(env, "auto") == 0) return {best, ""};
  if (std::strcmp(env, "baseline") == 0) return {CpuVariant::Baseline, ""};
  if (std::strcmp(env, "x86-64-v3") == 0) {
    if (v3_supported) return {CpuVariant::X86_64_V3, ""};
    return {CpuVariant::Baseline, "VRC_CPU=x86-64-v3: this CPU lacks AVX2 or another x86-64-v3 feature"};
  }
  return {CpuVariant::Baseline, std::string("VRC_CPU=") + env + ": not one of auto, baseline, x86-64-v3"};
}

const CpuChoice& startup_cpu_choice() {
  static const CpuChoice choice = choose_cpu_variant(std::getenv("VRC_CPU"), cpu_supports(CpuVariant::X86_64_V3));
  return choice;
}

namespace {
// -1 until the startup choice is read; then the variant.
std::atomic<int> current_variant{-1};
}  // namespace

CpuVariant ray_cpu_variant() {
  const int v = current_variant.load(std::memory_order_relaxed);
  if (v >= 0) return static_cast<CpuVariant>(v);
  const CpuChoice& chosen = startup_cpu_choice();
  int expected = -1;  // a set_ray_cpu_variant() in between wins
  if (current_variant.compare_exchange_strong(expected, static_cast<int>(chosen.variant), std::memory_order_relaxed) &&
      !chosen.problem.empty())
    spdlog::warn("{}; running baseline", chosen.problem);
  return static_cast<CpuVariant>(current_variant.load(std::memory_order_relaxed));
}

bool set_ray_cpu_variant(CpuVariant v) {
  if (!cpu_supports(v)) return false;
  current_variant.store(static_cast<int>(v), std::memory_order_relaxed);
  return true;
}

}  // namespace vrc
