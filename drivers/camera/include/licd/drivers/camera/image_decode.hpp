#pragma once
// In-memory image decoding for sources that carry images as bytes (ROS bags): the same
// OpenCV codecs as the EuRoC reader, behind licd types. No OpenCV in this header.
#include <cstddef>
#include <cstdint>
#include <span>

#include "licd/core/measurements.hpp"

namespace licd::camera {

// An encoded image (PNG, JPEG, PGM, ...) decoded to 8-bit gray; empty if undecodable.
GrayImage decode_gray_image(std::span<const std::uint8_t> encoded);

// Interleaved 8-bit RGB (bgr = false) or BGR rows of `step` bytes converted to gray with
// OpenCV's weights. Empty if the buffer cannot hold the image.
GrayImage gray_from_color(int width, int height, std::size_t step, std::span<const std::uint8_t> pixels,
                          bool bgr);

}  // namespace licd::camera
