// Fuzz the camera image checks and decoding (replays of damaged recordings): PNG chunk walk,
// PGM header, libpng / OpenCV decoding behind them. Invariants: no crash/UB; a decoded image
// has the size the header declared, within the expected size; damage always comes with a reason.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "licd/drivers/camera/euroc.hpp"
#include "licd/drivers/camera/image_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace licd::camera;
  const std::span<const std::uint8_t> bytes(data, size);
  for (const char* name : {"f.png", "f.pgm"}) {
    const DecodedImage d = decode_gray_image(bytes, name, {64, 48});
    if (d.check.ok() != !d.image.empty()) std::abort();
    if (!d.check.ok() && d.check.detail.empty()) std::abort();
    if (d.check.ok() && (d.image.width != 64 || d.image.height != 48)) std::abort();
  }
  return 0;
}
