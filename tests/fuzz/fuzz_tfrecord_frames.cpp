// libFuzzer target: any bytes as a TFRecord file of Waymo Frame records, and as one Frame message. The
// reader (strict and with skip_bad, which scans for the next good record after a bad length) and the
// Frame decoder may refuse the bytes with navee::Error but must never crash, leak, hang or read out of
// bounds. Random mutations almost always break a record's CRCs, so the input is also decoded directly as
// a Frame and, framed with correct CRCs, read back through the reader: both halves of the parser get
// inputs that reach their logic. Seeds: tests/fuzz/corpus/fuzz_tfrecord_frames/ (the shared fixture's
// three frames with each JPEG cut to its first 64 bytes, bare and framed, and all three as one file) and
// the fixture's first 64 KiB (scripts/run-fuzzers).

#include <navee/core/error.hpp>
#include <navee/io/tfrecord.hpp>
#include <navee/io/waymo.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace {

// Everything a decoded frame hands on is touched, so that ASan sees any bad size or pointer.
void use(const navee::waymo::Frame& frame) {
  size_t sum = frame.context_name.size() + frame.time_of_day.size();
  for (const auto& image : frame.images) {
    if (!image.jpeg.empty()) sum += static_cast<unsigned char>(image.jpeg.back());
    if (frame.labels(image.camera) != nullptr) ++sum;
  }
  for (const auto& labels : frame.camera_labels) {
    for (const auto& box : labels.boxes) {
      const navee::BoundingBox b = box.top_left();
      sum += box.id.size() + static_cast<size_t>(b.width > 0) + (navee::box_problem(b).empty() ? 1u : 0u);
    }
  }
  volatile size_t sink = sum;
  (void)sink;
}

void read_records(std::string_view bytes, bool skip_bad) {
  try {
    navee::TfRecordReader reader(bytes, "<fuzz>", {.skip_bad = skip_bad});
    std::string data;
    while (reader.next(data)) {
      if (reader.record_offset() + data.size() + 16 > bytes.size()) __builtin_trap();  // a record lies inside the file
      try {
        use(navee::waymo::decode_frame(data, "<fuzz record>"));
      } catch (const navee::Error&) {
      }
    }
    if (reader.position() != bytes.size()) __builtin_trap();  // the reader always gets to the end
  } catch (const navee::Error&) {
    if (skip_bad) __builtin_trap();  // with skip_bad, damage is a warning, never an error
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  read_records(bytes, false);
  read_records(bytes, true);
  try {
    use(navee::waymo::decode_frame(bytes, "<fuzz frame>"));
  } catch (const navee::Error&) {
  }
  // Framed with correct CRCs, the same bytes must read back as two records whatever they hold.
  const std::string framed = navee::tfrecord_frame(bytes) + navee::tfrecord_frame(bytes.substr(0, size / 2));
  navee::TfRecordReader reader(framed, "<fuzz framed>");
  std::string record;
  int records = 0;
  while (reader.next(record)) {
    ++records;
    try {
      use(navee::waymo::decode_frame(record, "<fuzz framed record>"));
    } catch (const navee::Error&) {
    }
  }
  if (records != 2 || !reader.warnings().empty()) __builtin_trap();
  return 0;
}
