// The orbit job that fuzz_client's client core submits, and whose run
// make_seeds records the client's seeds from: the master's messages in them
// are of its size, frames and pixel format.
#pragma once

#include "proto/messages.h"

namespace vrc::fuzz {

inline proto::SubmitJob client_seed_job() {
  proto::SubmitJob j;
  j.volume = "phantom";
  j.width = 16;
  j.height = 12;
  j.azimuths_deg = {0.0, 5.0, 5.0};
  j.pixel_format = 1;  // float RGBA, as the tests' orbit jobs
  return j;
}

}  // namespace vrc::fuzz
