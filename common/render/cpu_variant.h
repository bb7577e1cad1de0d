// Which build of the ray loop this process runs.
//
// The ray loop (ray_caster.cpp) is compiled twice: for baseline x86-64, which
// every slave can run, and for x86-64-v3 (AVX2, BMI1/2, F16C, LZCNT, MOVBE).
// The variant is picked once, at first use, from the CPU, unless the
// environment variable VRC_CPU names one: `baseline` or `x86-64-v3` (`auto`,
// or unset: the best the CPU runs). Both variants compute every float with
// the same IEEE operations in the same order (no FMA), so they give the same
// bytes: slaves on different CPUs still render the same image (DESIGN.md,
// invariant 1).
#pragma once

#include <string>

namespace vrc {

enum class CpuVariant { Baseline, X86_64_V3 };

// "baseline", "x86-64-v3": the names VRC_CPU takes and --stats reports.
const char* cpu_variant_name(CpuVariant v);
// True if this CPU (and its OS) can run the variant.
bool cpu_supports(CpuVariant v);

struct CpuChoice {
  CpuVariant variant = CpuVariant::Baseline;
  std::string problem;  // why VRC_CPU was not followed; empty if it was (or is unset)
};
// The variant for VRC_CPU = `env` (nullptr: unset) on a CPU that can, or
// cannot, run x86-64-v3. An unknown name, or a variant the CPU cannot run,
// gives the baseline and says why.
CpuChoice choose_cpu_variant(const char* env, bool v3_supported);

// The choice from VRC_CPU and this CPU, made once.
const CpuChoice& startup_cpu_choice();
// The variant advance_ray() runs now: the startup choice unless set since
// (its problem, if any, is logged as a warning at the first call).
CpuVariant ray_cpu_variant();
// Makes advance_ray() run `v` from now on (tests, benchmarks); false, and no
// change, if the CPU cannot run it.
bool set_ray_cpu_variant(CpuVariant v);

}  // namespace vrc
