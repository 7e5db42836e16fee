#include "core/link/telemetry_messages.hpp"

#include <bit>

#include "core/link/message_codec.hpp"
#include "core/link/session_messages.hpp"

namespace fivebar::link {

using detail::badPayload;

// ---- SUBSCRIBE ----

std::optional<LinkError> Subscribe::check() const {
  if (decimation < 1) {
    return badPayload(kType, "field 'decimation' expected 1..65535, got 0");
  }
  if (maxRowsPerFrame > kMaxTelemetryRows) {
    return badPayload(kType, "field 'max_rows_per_frame' expected 0.." +
                                 std::to_string(kMaxTelemetryRows) + ", got " +
                                 std::to_string(maxRowsPerFrame));
  }
  return std::nullopt;
}

Bytes Subscribe::encodePayload() const {
  detail::throwIfInvalid(check());
  Bytes out;
  ByteWriter w(out);
  w.u16(decimation);
  w.u16(maxRowsPerFrame);
  return out;
}

Bytes Subscribe::encode(std::uint32_t sequence) const {
  return detail::encodeMessageFrame(*this, sequence);
}

Decoded<Subscribe> Subscribe::decodePayload(ByteView payload) {
  if (auto e = detail::expectSize(kType, payload, 4)) return *e;
  ByteReader r(payload);
  Subscribe m;
  r.u16(m.decimation);
  r.u16(m.maxRowsPerFrame);
  return detail::checked(std::move(m));
}

Decoded<Subscribe> Subscribe::decode(const Frame& frame) {
  return detail::decodeMessageFrame<Subscribe>(frame);
}

// ---- SUBSCRIBED ----

std::optional<LinkError> Subscribed::check() const {
  if (decimation == 0) {
    if (rowsPerFrame != 0 || columnCount != 0) {
      return badPayload(kType,
                        "expected rows_per_frame 0 and column_count 0 when not "
                        "subscribed (decimation 0), got " +
                            std::to_string(rowsPerFrame) + " and " + std::to_string(columnCount));
    }
    return std::nullopt;
  }
  if (rowsPerFrame < 1 || rowsPerFrame > kMaxTelemetryRows) {
    return badPayload(kType, "field 'rows_per_frame' expected 1.." +
                                 std::to_string(kMaxTelemetryRows) + ", got " +
                                 std::to_string(rowsPerFrame));
  }
  if (columnCount < 1 || columnCount > kMaxTraceColumns) {
    return badPayload(kType, "field 'column_count' expected 1.." +
                                 std::to_string(kMaxTraceColumns) + ", got " +
                                 std::to_string(columnCount));
  }
  return std::nullopt;
}

Bytes Subscribed::encodePayload() const {
  detail::throwIfInvalid(check());
  Bytes out;
  ByteWriter w(out);
  w.u32(requestSeq);
  w.u16(decimation);
  w.u16(rowsPerFrame);
  w.u16(columnCount);
  w.u16(0);
  return out;
}

Bytes Subscribed::encode(std::uint32_t sequence) const {
  return detail::encodeMessageFrame(*this, sequence);
}

Decoded<Subscribed> Subscribed::decodePayload(ByteView payload) {
  if (auto e = detail::expectSize(kType, payload, 12)) return *e;
  ByteReader r(payload);
  Subscribed m;
  std::uint16_t reserved = 0;
  r.u32(m.requestSeq);
  r.u16(m.decimation);
  r.u16(m.rowsPerFrame);
  r.u16(m.columnCount);
  r.u16(reserved);
  return detail::checked(std::move(m));
}

Decoded<Subscribed> Subscribed::decode(const Frame& frame) {
  return detail::decodeMessageFrame<Subscribed>(frame);
}

// ---- TELEMETRY ----

std::optional<LinkError> Telemetry::check() const {
  if (columnCount < 1 || columnCount > kMaxTraceColumns) {
    return badPayload(kType, "field 'column_count' expected 1.." +
                                 std::to_string(kMaxTraceColumns) + ", got " +
                                 std::to_string(columnCount));
  }
  if (rowCount < 1 || rowCount > kMaxTelemetryRows) {
    return badPayload(kType, "field 'row_count' expected 1.." + std::to_string(kMaxTelemetryRows) +
                                 ", got " + std::to_string(rowCount));
  }
  const std::size_t cells = std::size_t{columnCount} * rowCount;
  if (kTelemetryHeaderBytes + 8 * cells > kMaxPayloadSize) {
    return badPayload(
        kType, "expected row_count * column_count * 8 + 16 <= " + std::to_string(kMaxPayloadSize) +
                   " bytes, got " + std::to_string(rowCount) + " rows of " +
                   std::to_string(columnCount) + " columns");
  }
  if (values.size() != cells) {
    return badPayload(kType, "expected " + std::to_string(cells) + " values (" +
                                 std::to_string(rowCount) + " rows of " +
                                 std::to_string(columnCount) + "), got " +
                                 std::to_string(values.size()));
  }
  return std::nullopt;
}

Bytes Telemetry::encodePayload() const {
  detail::throwIfInvalid(check());
  Bytes out;
  out.reserve(kTelemetryHeaderBytes + 8 * values.size());
  ByteWriter w(out);
  w.u64(firstRowSeq);
  w.u16(columnCount);
  w.u16(rowCount);
  w.u32(0);
  for (double v : values) {
    w.f64(v);
  }
  return out;
}

Bytes Telemetry::encode(std::uint32_t sequence) const {
  return detail::encodeMessageFrame(*this, sequence);
}

Decoded<Telemetry> Telemetry::decodePayload(ByteView payload) {
  if (payload.size() < kTelemetryHeaderBytes) {
    return badPayload(kType, "expected at least " + std::to_string(kTelemetryHeaderBytes) +
                                 " bytes, got " + std::to_string(payload.size()));
  }
  ByteReader r(payload);
  Telemetry m;
  std::uint32_t reserved = 0;
  r.u64(m.firstRowSeq);
  r.u16(m.columnCount);
  r.u16(m.rowCount);
  r.u32(reserved);
  const std::size_t cells = std::size_t{m.columnCount} * m.rowCount;
  if (r.remaining() != 8 * cells) {
    return badPayload(kType, "expected " + std::to_string(kTelemetryHeaderBytes + 8 * cells) +
                                 " bytes for " + std::to_string(m.rowCount) + " rows of " +
                                 std::to_string(m.columnCount) + " float64, got " +
                                 std::to_string(payload.size()));
  }
  m.values.resize(cells);
  for (double& v : m.values) {
    r.f64(v);
  }
  return detail::checked(std::move(m));
}

Decoded<Telemetry> Telemetry::decode(const Frame& frame) {
  return detail::decodeMessageFrame<Telemetry>(frame);
}

bool Telemetry::operator==(const Telemetry& other) const {
  if (firstRowSeq != other.firstRowSeq || columnCount != other.columnCount ||
      rowCount != other.rowCount || values.size() != other.values.size()) {
    return false;
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (std::bit_cast<std::uint64_t>(values[i]) != std::bit_cast<std::uint64_t>(other.values[i])) {
      return false;
    }
  }
  return true;
}

}  // namespace fivebar::link
