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

std::string CsvField(const std::string& name) {
  if (name.find_first_of(",\"\r\n") == std::string::npos) return name;
  std::string quoted = "\"";
  for (const char c : name) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + '"';
}

void SystemSampleCsvWriter::WriteHeader(bool q, bool v, bool a, bool contact) {
  q_ = q, v_ = v, a_ = a, contact_ = contact;
  std::string line = "t";
  const auto columns = [&line](bool wanted, const std::vector<std::string>& names,
                               const char* prefix) {
    if (!wanted) return;
    for (const std::string& name : names) line += "," + CsvField(prefix + name);
  };
  columns(q_, coordinates_, "");
  columns(v_, coordinates_, "v_");
  columns(a_, coordinates_, "a_");
  columns(contact_, clearances_, "contact_");
  *out_ << line << '\n';
}

void SystemSampleCsvWriter::WriteChunk(const gearrattle::v1::SystemSampleColumns& samples) {
  const int rows = samples.t_s_size();
  const int n = static_cast<int>(coordinates_.size());
  const int e = static_cast<int>(clearances_.size());
  const auto width = [rows](bool wanted, int per_row) { return wanted ? rows * per_row : 0; };
  if (samples.q_size() != width(q_, n) || samples.v_size() != width(v_, n) ||
      samples.a_size() != width(a_, n) || samples.contact_size() != width(contact_, e)) {
    throw std::runtime_error("the server sent a system chunk whose columns do not match its " +
                             std::to_string(n) + " coordinates and " + std::to_string(e) +
                             " clearances (t has " + std::to_string(rows) + " values)");
  }
  std::string text;
  text.reserve(static_cast<std::size_t>(rows) * static_cast<std::size_t>(24 * (3 * n + 1) + 3 * e));
  const auto append = [&text](const google::protobuf::RepeatedField<double>& column, int begin,
                              int count) {
    for (int j = begin; j < begin + count; ++j) {
      text += ',';
      AppendDouble(column.Get(j), &text);
    }
  };
  for (int i = 0; i < rows; ++i) {
    AppendDouble(samples.t_s(i), &text);
    if (q_) append(samples.q(), i * n, n);
    if (v_) append(samples.v(), i * n, n);
    if (a_) append(samples.a(), i * n, n);
    if (contact_) {
      for (int j = i * e; j < (i + 1) * e; ++j) text += ',' + std::to_string(samples.contact(j));
    }
    text += '\n';
  }
  out_->write(text.data(), static_cast<std::streamsize>(text.size()));
}

void SystemEventCsvWriter::WriteHeader() { *out_ << kHeader << '\n'; }

void SystemEventCsvWriter::WriteEvents(
    const google::protobuf::RepeatedPtrField<gearrattle::v1::SystemClearanceEvent>& events) {
  std::string text;
  for (const gearrattle::v1::SystemClearanceEvent& event : events) {
    AppendDouble(event.t_s(), &text);
    text += ',';
    const auto index = static_cast<std::size_t>(event.clearance());
    text += index < clearances_.size() ? CsvField(clearances_[index]) : std::to_string(index);
    text += event.upper() ? ",upper" : ",lower";
    text += event.enter() ? ",enter," : ",leave,";
    AppendDouble(event.gap_rate(), &text);
    text += '\n';
  }
  out_->write(text.data(), static_cast<std::streamsize>(text.size()));
}

}  // namespace gearrattle::cli
