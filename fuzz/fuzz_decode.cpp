// libFuzzer target: the envelope decoder and the wire conversions behind it.
// Any bytes: decode() returns a message or an error and never throws; what
// it returns re-encodes to bytes that decode to the same message; and the
// conversions to the renderer's types either give a value or refuse with
// ProtocolError.
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "common/render/transfer_function.h"
#include "common/volume/synthetic_volumes.h"
#include "proto/codec.h"
#include "proto/convert.h"

using namespace vrc;
using namespace vrc::proto;

namespace {

template <class F>
void refused_or_fine(F&& f) {
  try {
    f();
  } catch (const ProtocolError&) {
  } catch (const nlohmann::json::exception&) {
  } catch (const TransferFunctionError&) {
  }
}

void convert(const Message& m) {
  static const VolumeMeta meta = make_bricks(shepp_logan_volume(16), 8).meta;
  if (const auto* s = std::get_if<JobSetup>(&m)) {
    refused_or_fine([&] { from_msg(s->volume); });
    refused_or_fine([&] { from_msg(s->settings); });
    refused_or_fine([&] { parse_transfer_function(nlohmann::json::parse(s->tf_json), "tf"); });
  } else if (const auto* j = std::get_if<SubmitJob>(&m)) {
    refused_or_fine([&] { from_msg(j->settings); });
    refused_or_fine([&] { parse_transfer_function(nlohmann::json::parse(j->tf_json), "tf"); });
  } else if (const auto* c = std::get_if<NewComputation>(&m)) {
    refused_or_fine([&] { from_msg(c->camera); });
  } else if (const auto* d = std::get_if<VoxelData>(&m)) {
    refused_or_fine([&] { from_voxel_data(*d, meta); });
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Decoded d = decode(std::string_view(reinterpret_cast<const char*>(data), size));
  if (!d.message) {
    if (d.error.empty()) std::abort();  // a refusal always says why
    return 0;
  }
  const std::string again = encode(*d.message);
  const Decoded back = decode(again);
  if (!back.message || back.message->index() != d.message->index() || encode(*back.message) != again) std::abort();
  convert(*d.message);
  return 0;
}
