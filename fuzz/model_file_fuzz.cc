// A3N model files: the bytes as an RPN and as a grasp model file (LoadRpn, LoadGrasp), as
// `pomona run/eval/train --init` read --weights.

#include <string>

#include "fuzz/fuzz_common.h"
#include "perception/a3n/grasp_net.h"
#include "perception/a3n/rpn_net.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::filesystem::path file = pomona::fuzz::FreshScratch() / "model.pt";
  pomona::fuzz::WriteBytes(file, std::string(reinterpret_cast<const char*>(data), size));
  pomona::fuzz::ExpectClearError([&] { pomona::a3n::LoadRpn(file.string()); });
  pomona::fuzz::ExpectClearError([&] { pomona::a3n::LoadGrasp(file.string()); });
  return 0;
}
