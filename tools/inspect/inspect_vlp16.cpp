// lic-inspect vlp16 / vlp16-position: the VLP-16 decoder's view of a capture, one line per
// return (CSV) or per position packet (JSON). These formats are compared with other decoders:
// keep them exactly.
#include <array>
#include <cstdio>
#include <memory>
#include <set>
#include <string>

#include "inspect_commands.hpp"
#include "licd/drivers/vlp16/decoder.hpp"
#include "licd/drivers/vlp16/source.hpp"
#include "licd/drivers/vlp16/sweep.hpp"
#include "licd/drivers/vlp16/time.hpp"
#include "licd/drivers/vlp16/wire.hpp"

namespace {

using namespace licd::vlp16;

struct FileOptions {
  std::string path;
  std::string model;  // empty: from the product id
};

// Feeds every datagram of a pcap (data and position ports) or a raw payload file.
void read_capture(const std::string& path, const DatagramHandler& handler, FileReadStats& stats) {
  const bool ok = looks_like_pcap(path) ? read_pcap(path, handler, stats)
                                        : read_raw_payloads(path, handler, stats);
  if (!ok) {
    std::fprintf(stderr, "lic-inspect: %s\n", stats.error.c_str());
    throw CLI::RuntimeError(1);
  }
  if (!stats.error.empty()) std::fprintf(stderr, "lic-inspect: read error: %s\n", stats.error.c_str());
}

bool is_data(const Datagram& d) {
  return d.dst_port != 0 ? d.dst_port == kDataPort : d.payload.size() == kDataPacketSize;
}
bool is_position(const Datagram& d) {
  return d.dst_port != 0 ? d.dst_port == kPositionPort : d.payload.size() == kPositionPacketSize;
}

void print_rejections(const std::array<std::uint64_t, kParseStatusCount>& rejected) {
  for (int s = 1; s < kParseStatusCount; ++s) {
    if (rejected[static_cast<std::size_t>(s)] == 0) continue;
    std::fprintf(stderr, "  rejected (%s): %llu\n", to_string(static_cast<ParseStatus>(s)),
                 static_cast<unsigned long long>(rejected[static_cast<std::size_t>(s)]));
  }
}

void print_file_stats(const FileReadStats& f) {
  if (f.truncated + f.not_udp + f.other_port == 0) return;
  std::fprintf(stderr, "skipped: %llu truncated, %llu not UDP, %llu other ports\n",
               static_cast<unsigned long long>(f.truncated),
               static_cast<unsigned long long>(f.not_udp),
               static_cast<unsigned long long>(f.other_port));
}

void run_vlp16(const FileOptions& options) {
  DecoderConfig config;
  config.dual_selection = ReturnSelection::All;  // every return as sent, in packet order
  if (options.model == "vlp16") config.model = Model::Vlp16;
  if (options.model == "puck-hires") config.model = Model::PuckHiRes;
  config.on_warning = [](const std::string& w) { std::fprintf(stderr, "warning: %s\n", w.c_str()); };
  PacketDecoder decoder(config);
  HourTimeResolver resolver;
  PacketContinuity continuity;
  auto raw = std::make_unique<RawDataPacket>();
  auto decoded = std::make_unique<DecodedPacket>();
  std::array<std::uint64_t, kParseStatusCount> rejected{};
  std::set<std::string> modes, products;
  std::uint64_t packets = 0, returns = 0;
  std::uint64_t index = 0;  // among the capture's data packets, rejected ones included

  std::printf("packet,block,channel,laser,time_us,azimuth_deg,distance_m,reflectivity,x,y,z\n");
  FileReadStats file_stats;
  read_capture(options.path, [&](const Datagram& d) {
    if (!is_data(d)) return;
    const std::uint64_t packet_index = index++;
    const ParseStatus status = parse_data_packet(d.payload, *raw);
    if (status != ParseStatus::Ok) {
      ++rejected[static_cast<std::size_t>(status)];
      return;
    }
    continuity.check(raw->return_mode, resolver.resolve(raw->timestamp_us, d.utc_ns));
    decoder.decode(*raw, *decoded);
    modes.insert(to_string(raw->return_mode));
    char product[8];
    std::snprintf(product, sizeof product, "0x%02x", raw->product_id);
    products.insert(product);
    for (const DecodedReturn& r : decoded->view()) {
      std::printf("%llu,%d,%d,%d,%.3f,%.6f,%.3f,%d,%.6f,%.6f,%.6f\n",
                  static_cast<unsigned long long>(packet_index), r.block, r.channel, r.laser,
                  raw->timestamp_us + r.time_offset_us(), r.azimuth_deg, r.distance_m,
                  r.reflectivity, r.x, r.y, r.z);
    }
    returns += decoded->count;
    ++packets;
  }, file_stats);
  std::fflush(stdout);

  auto join = [](const std::set<std::string>& s) {
    std::string out;
    for (const auto& v : s) out += (out.empty() ? "" : ",") + v;
    return out.empty() ? std::string("-") : out;
  };
  std::fprintf(stderr, "packets: %llu\nreturns: %llu\nreturn mode: %s\nproduct id: %s\n",
               static_cast<unsigned long long>(packets), static_cast<unsigned long long>(returns),
               join(modes).c_str(), join(products).c_str());
  std::fprintf(stderr,
               "gaps: %llu (%llu packets lost, %llu out of order, %llu duplicates, %llu overlapping,"
               " %llu clock steps)\n",
               static_cast<unsigned long long>(continuity.gaps()),
               static_cast<unsigned long long>(continuity.lost()),
               static_cast<unsigned long long>(continuity.out_of_order()),
               static_cast<unsigned long long>(continuity.duplicates()),
               static_cast<unsigned long long>(continuity.overlapping()),
               static_cast<unsigned long long>(continuity.clock_steps()));
  std::fprintf(stderr, "model: %s%s\n", to_string(config.model.value_or(decoded->model)),
               config.model ? " (configured)" : "");
  print_rejections(rejected);
  if (decoder.stats().rejected_blocks != 0) {
    std::fprintf(stderr, "  rejected blocks (azimuth > 36000): %llu\n",
                 static_cast<unsigned long long>(decoder.stats().rejected_blocks));
  }
  print_file_stats(file_stats);
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out;
}

std::string strip_line_end(std::string s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == '\n')) s.pop_back();
  return s;
}

void run_vlp16_position(const FileOptions& options) {
  std::array<std::uint64_t, kParseStatusCount> rejected{};
  std::uint64_t packets = 0;
  RawPositionPacket packet;
  FileReadStats file_stats;
  read_capture(options.path, [&](const Datagram& d) {
    if (!is_position(d)) return;
    const ParseStatus status = parse_position_packet(d.payload, packet);
    if (status != ParseStatus::Ok) {
      ++rejected[static_cast<std::size_t>(status)];
      return;
    }
    std::printf("{\"timestamp_us\": %u, \"pps\": \"%s\", \"nmea\": \"%s\"}\n", packet.timestamp_us,
                to_string(packet.pps), json_escape(strip_line_end(packet.nmea)).c_str());
    ++packets;
  }, file_stats);
  std::fflush(stdout);
  std::fprintf(stderr, "position packets: %llu\n", static_cast<unsigned long long>(packets));
  print_rejections(rejected);
  print_file_stats(file_stats);
}

}  // namespace

void add_vlp16_commands(CLI::App& app) {
  auto options = std::make_shared<FileOptions>();
  CLI::App* data = app.add_subcommand(
      "vlp16", "VLP-16 data packets (pcap or raw 1206-byte payloads) to CSV, one row per return");
  data->add_option("--model", options->model, "laser geometry; default: from the product id")
      ->check(CLI::IsMember({"vlp16", "puck-hires"}));
  data->add_option("FILE", options->path, "pcap capture or raw payload file")
      ->required()
      ->check(CLI::ExistingFile);
  data->callback([options] { run_vlp16(*options); });

  auto position_options = std::make_shared<FileOptions>();
  CLI::App* position =
      app.add_subcommand("vlp16-position", "VLP-16 position packets to JSON lines");
  position->add_option("FILE", position_options->path, "pcap capture or raw payload file")
      ->required()
      ->check(CLI::ExistingFile);
  position->callback([position_options] { run_vlp16_position(*position_options); });
}
