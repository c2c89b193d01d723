#include "csv_writer.h"

#include <charconv>
#include <stdexcept>
#include <string>

#include "json_output.h"

namespace gearrattle::cli {
namespace {

// Shortest text that reads back to the same double: exact and about half the bytes of %.17g.
void AppendDouble(double value, std::string* line) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  line->append(buffer, result.ptr);
}

}  // namespace

void SampleCsvWriter::WriteHeader() { *out_ << kHeader << '\n'; }

void SampleCsvWriter::WriteChunk(const gearrattle::v1::SampleColumns& samples) {
  const int rows = samples.t_s_size();
  const bool complete = samples.x_m_size() == rows && samples.v_m_s_size() == rows &&
                        samples.a_m_s2_size() == rows && samples.damping_force_n_size() == rows &&
                        samples.stiffness_force_n_size() == rows && samples.region_size() == rows;
  if (!complete) {
    throw std::runtime_error("the server sent a chunk whose columns differ in length (t_s has " +
                             std::to_string(rows) + " values)");
  }
  std::string text;
  text.reserve(static_cast<std::size_t>(rows) * 128);
  for (int i = 0; i < rows; ++i) {
    AppendDouble(samples.t_s(i), &text);
    text += ',';
    AppendDouble(samples.x_m(i), &text);
    text += ',';
    AppendDouble(samples.v_m_s(i), &text);
    text += ',';
    AppendDouble(samples.a_m_s2(i), &text);
    text += ',';
    AppendDouble(samples.damping_force_n(i), &text);
    text += ',';
    AppendDouble(samples.stiffness_force_n(i), &text);
    text += ',';
    text += std::to_string(samples.region(i));
    text += '\n';
  }
  out_->write(text.data(), static_cast<std::streamsize>(text.size()));
  rows_written_ += static_cast<std::uint64_t>(rows);
}

void EventCsvWriter::WriteHeader() { *out_ << kHeader << '\n'; }

void EventCsvWriter::WriteEvents(
    const google::protobuf::RepeatedPtrField<gearrattle::v1::ContactEvent>& events) {
  std::string text;
  for (const gearrattle::v1::ContactEvent& event : events) {
    AppendDouble(event.t_s(), &text);
    text += ',';
    text += ContactSideName(event.side());
    text += event.enter() ? ",enter," : ",leave,";
    AppendDouble(event.v_m_s(), &text);
    text += '\n';
  }
  out_->write(text.data(), static_cast<std::streamsize>(text.size()));
  rows_written_ += static_cast<std::uint64_t>(events.size());
}

}  // namespace gearrattle::cli
