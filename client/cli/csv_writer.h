// Streaming CSV for `simulate`: each chunk is written as it arrives, so a run of 10^8
// samples needs no more client memory than one chunk. Column names carry their units.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {

class SampleCsvWriter {
 public:
  // "t_s,x_m,v_m_s,a_m_s2,damping_force_n,stiffness_force_n,region"
  static constexpr const char* kHeader =
      "t_s,x_m,v_m_s,a_m_s2,damping_force_n,stiffness_force_n,region";

  explicit SampleCsvWriter(std::ostream* out) : out_(out) {}
  void WriteHeader();
  // Throws std::runtime_error when the chunk's columns differ in length (a broken server).
  void WriteChunk(const gearrattle::v1::SampleColumns& samples);
  std::uint64_t rows_written() const { return rows_written_; }

 private:
  std::ostream* out_;
  std::uint64_t rows_written_ = 0;
};

class EventCsvWriter {
 public:
  // side: driving | driven; transition: enter | leave.
  static constexpr const char* kHeader = "t_s,side,transition,v_m_s";

  explicit EventCsvWriter(std::ostream* out) : out_(out) {}
  void WriteHeader();
  void WriteEvents(const google::protobuf::RepeatedPtrField<gearrattle::v1::ContactEvent>& events);
  std::uint64_t rows_written() const { return rows_written_; }

 private:
  std::ostream* out_;
  std::uint64_t rows_written_ = 0;
};

// A system's samples: "t,<q names>,v_<q names>,a_<q names>,contact_<clearance names>"
// (units the system's own; contact +1 upper stop, -1 lower stop, 0 between), the columns
// the request's channels selected.
class SystemSampleCsvWriter {
 public:
  SystemSampleCsvWriter(std::ostream* out, std::vector<std::string> coordinates,
                        std::vector<std::string> clearances)
      : out_(out), coordinates_(std::move(coordinates)), clearances_(std::move(clearances)) {}
  // The header of the columns a chunk will carry.
  void WriteHeader(bool q, bool v, bool a, bool contact);
  // Throws std::runtime_error when a chunk's columns do not match the header.
  void WriteChunk(const gearrattle::v1::SystemSampleColumns& samples);

 private:
  std::ostream* out_;
  std::vector<std::string> coordinates_, clearances_;
  bool q_ = true, v_ = true, a_ = true, contact_ = true;
};

// A system's events: "t,clearance,stop,transition,gap_rate" (stop: upper | lower).
class SystemEventCsvWriter {
 public:
  static constexpr const char* kHeader = "t,clearance,stop,transition,gap_rate";
  SystemEventCsvWriter(std::ostream* out, std::vector<std::string> clearances)
      : out_(out), clearances_(std::move(clearances)) {}
  void WriteHeader();
  void WriteEvents(
      const google::protobuf::RepeatedPtrField<gearrattle::v1::SystemClearanceEvent>& events);

 private:
  std::ostream* out_;
  std::vector<std::string> clearances_;
};

// A name as one CSV field: quoted (inner quotes doubled) when it holds a comma, a quote
// or a line break.
std::string CsvField(const std::string& name);

}  // namespace gearrattle::cli
