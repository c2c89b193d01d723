// Streaming CSV for `simulate`: each chunk is written as it arrives, so a run of 10^8
// samples needs no more client memory than one chunk. Column names carry their units.
#pragma once

#include <cstdint>
#include <ostream>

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

}  // namespace gearrattle::cli
