#ifndef RBPLAN_CLIENT_LOAD_JSON_WRITER_H_
#define RBPLAN_CLIENT_LOAD_JSON_WRITER_H_

// The load report's JSON writer: client/json_writer.h in the report's style,
// indented two spaces (a file people read) with numbers to 6 decimals (report
// values are ms with ns resolution).

#include "client/json_writer.h"

namespace rbplan::load {

inline constexpr client::JsonStyle kReportJsonStyle = {client::JsonLayout::kIndented,
                                                       client::JsonNumberFormat::kFixed6,
                                                       /*escape_html=*/false};

class JsonWriter : public client::JsonWriter {
 public:
  JsonWriter() : client::JsonWriter(kReportJsonStyle) {}
};

}  // namespace rbplan::load

#endif  // RBPLAN_CLIENT_LOAD_JSON_WRITER_H_
