// vrc-bench-resample: a volume resampled to other dimensions, trilinearly, as
// a raw NRRD (a .nhdr and its data file), for bench/big-volume: a real CT
// made as large as a dataset of gigabytes, with the voxels it would have.
//
//   vrc-bench-resample IN OUT.nhdr NXxNYxNZ|same
//
// `same` keeps the input's dimensions: the voxels as vrc loads them (any
// format it reads, in its LPS axes, with its spacing; the origin, as below,
// at 0), as the raw NRRD that bench/render's VTK baseline reads
// (bench/render --volume).
// Voxel i of an axis of n voxels samples the input at i (m - 1) / (n - 1), m
// its voxels there, and the spacing shrinks by the same factor, so the
// volume keeps its extent. The result is rounded to the input's integer type
// (integer types only: the CTs and MRIs of scripts/prepare-data). Its origin
// and axes are the NRRD defaults (the sample CT's). Written a slice at a
// time, so it needs the input and one output slice in memory.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "common/volume/volume_io.h"

namespace {

using vrc::Volume;

std::array<std::int64_t, 3> parse_dims(const std::string& s) {
  std::array<std::int64_t, 3> d{};
  char x1 = 0, x2 = 0;
  long long a = 0, b = 0, c = 0;
  if (std::sscanf(s.c_str(), "%lld%c%lld%c%lld", &a, &x1, &b, &x2, &c) != 5 || x1 != 'x' || x2 != 'x' || a < 2 ||
      b < 2 || c < 2)
    throw std::runtime_error("dimensions must be NXxNYxNZ, each at least 2: '" + s + "'");
  d = {a, b, c};
  return d;
}

template <class T>
void resample(const Volume& in, const std::array<std::int64_t, 3>& out_dims, std::ofstream& out) {
  static_assert(std::is_integral_v<T>);
  const T* v = reinterpret_cast<const T*>(in.voxels.data());
  const std::int64_t nx = in.dims[0], ny = in.dims[1];
  auto at = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
    return static_cast<double>(v[x + nx * (y + ny * z)]);
  };
  // Per output index on an axis: the input cell and the fraction into it.
  auto axis = [&](int a) {
    std::vector<std::pair<std::int64_t, double>> m(static_cast<std::size_t>(out_dims[a]));
    const double scale = static_cast<double>(in.dims[a] - 1) / static_cast<double>(out_dims[a] - 1);
    for (std::int64_t i = 0; i < out_dims[a]; ++i) {
      const double p = static_cast<double>(i) * scale;
      const std::int64_t c = std::min<std::int64_t>(static_cast<std::int64_t>(p), in.dims[a] - 2);
      m[static_cast<std::size_t>(i)] = {c, p - static_cast<double>(c)};
    }
    return m;
  };
  const auto mx = axis(0), my = axis(1), mz = axis(2);
  std::vector<T> slice(static_cast<std::size_t>(out_dims[0] * out_dims[1]));
  for (const auto& [z, fz] : mz) {
    for (std::int64_t j = 0; j < out_dims[1]; ++j) {
      const auto [y, fy] = my[static_cast<std::size_t>(j)];
      for (std::int64_t i = 0; i < out_dims[0]; ++i) {
        const auto [x, fx] = mx[static_cast<std::size_t>(i)];
        auto lerp = [](double a, double b, double t) { return a + t * (b - a); };
        auto row = [&](std::int64_t yy, std::int64_t zz) { return lerp(at(x, yy, zz), at(x + 1, yy, zz), fx); };
        const double value = lerp(lerp(row(y, z), row(y + 1, z), fy), lerp(row(y, z + 1), row(y + 1, z + 1), fy), fz);
        slice[static_cast<std::size_t>(i + out_dims[0] * j)] = static_cast<T>(std::lround(value));
      }
    }
    out.write(reinterpret_cast<const char*>(slice.data()), static_cast<std::streamsize>(slice.size() * sizeof(T)));
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: vrc-bench-resample IN OUT.nhdr NXxNYxNZ|same\n");
    return 2;
  }
  try {
    const std::filesystem::path out_path = argv[2];
    if (out_path.extension() != ".nhdr") throw std::runtime_error("the output must be a .nhdr");
    vrc::LoadLimits limits;
    const Volume in = vrc::load_volume(argv[1], limits);
    const auto dims = std::string(argv[3]) == "same" ? in.dims : parse_dims(argv[3]);
    for (int a = 0; a < 3; ++a)
      if (in.dims[a] < 2) throw std::runtime_error("the input needs at least 2 voxels on every axis");
    std::filesystem::path data_path = out_path;
    data_path.replace_extension(".raw");
    std::ofstream data(data_path, std::ios::binary | std::ios::trunc);
    if (!data) throw std::runtime_error("cannot write " + data_path.string());
    vrc::with_scalar_type(in.type, [&](auto zero) {
      using T = decltype(zero);
      if constexpr (std::is_integral_v<T>) resample<T>(in, dims, data);
      else throw std::runtime_error("only integer voxel types are resampled");
    });
    data.close();
    if (!data) throw std::runtime_error("write error in " + data_path.string());
    double spacing[3];
    for (int a = 0; a < 3; ++a)
      spacing[a] = in.spacing[a] * static_cast<double>(in.dims[a] - 1) / static_cast<double>(dims[a] - 1);
    std::ofstream header(out_path, std::ios::trunc);
    header << fmt::format(
        "NRRD0004\n# {} resampled to {}x{}x{} by vrc-bench-resample\ntype: {}\ndimension: 3\nsizes: {} {} {}\n"
        "spacings: {:.17g} {:.17g} {:.17g}\nencoding: raw\nendian: "
        "little\ndata file: {}\n",
        std::filesystem::path(argv[1]).filename().string(), dims[0], dims[1], dims[2], vrc::scalar_name(in.type),
        dims[0], dims[1], dims[2], spacing[0], spacing[1], spacing[2], data_path.filename().string());
    if (!header) throw std::runtime_error("cannot write " + out_path.string());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vrc-bench-resample: %s\n", e.what());
    return 1;
  }
  return 0;
}
