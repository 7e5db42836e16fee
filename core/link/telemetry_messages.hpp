#pragma once
// Telemetry messages: SUBSCRIBE, SUBSCRIBED, UNSUBSCRIBE, TELEMETRY. Interface of every struct:
// see session_messages.hpp.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "core/link/byte_io.hpp"
#include "core/link/decoded.hpp"
#include "core/link/empty_message.hpp"
#include "core/link/frame.hpp"
#include "core/link/protocol.hpp"

namespace fivebar::link {

/// The trace columns of the engine, in order, as the controller names them in WELCOME: the 21
/// of version 1.0/1.1, then (from minor version 2 on) `sdot`, the governor's path speed.
inline constexpr std::array<std::string_view, 22> kTraceColumns{
    "t",   "x_ref", "y_ref", "vx_ref", "vy_ref", "ax_ref", "ay_ref", "x",    "y",    "vx", "vy",
    "u_x", "u_y",   "v_x",   "v_y",    "d",      "q1",     "q2",     "tau1", "tau2", "k",  "sdot"};
/// How many of kTraceColumns a session below minor version 2 gets (the leading ones).
inline constexpr std::size_t kTraceColumnsV1 = 21;
/// The first minor version whose sessions get every column of kTraceColumns (`sdot`).
inline constexpr std::uint16_t kSdotMinor = 2;

/// Most rows in one TELEMETRY frame.
inline constexpr std::uint16_t kMaxTelemetryRows = 4096;
inline constexpr std::size_t kTelemetryHeaderBytes = 16;

/// 0x30, client -> server, binary: u16 decimation (>= 1; 1 = every cycle), u16 max_rows_per_frame
/// (0 = the server chooses, else 1..4096).
struct Subscribe {
  static constexpr MessageType kType = MessageType::kSubscribe;
  std::uint16_t decimation = 1;
  std::uint16_t maxRowsPerFrame = 0;

  std::optional<LinkError> check() const;
  Bytes encodePayload() const;
  Bytes encode(std::uint32_t sequence) const;
  static Decoded<Subscribe> decodePayload(ByteView payload);
  static Decoded<Subscribe> decode(const Frame& frame);
  bool operator==(const Subscribe&) const = default;
};

/// 0x31, server -> client, binary: u32 request_seq, u16 decimation (0 = not subscribed),
/// u16 rows_per_frame, u16 column_count, u16 reserved. Row sequence numbers restart at 0.
struct Subscribed {
  static constexpr MessageType kType = MessageType::kSubscribed;
  std::uint32_t requestSeq = kNoRequest;
  std::uint16_t decimation = 0;
  std::uint16_t rowsPerFrame = 0;
  std::uint16_t columnCount = 0;

  std::optional<LinkError> check() const;
  Bytes encodePayload() const;
  Bytes encode(std::uint32_t sequence) const;
  static Decoded<Subscribed> decodePayload(ByteView payload);
  static Decoded<Subscribed> decode(const Frame& frame);
  bool operator==(const Subscribed&) const = default;
};

/// 0x32, client -> server, empty payload; answered by SUBSCRIBED with decimation 0.
using Unsubscribe = EmptyMessage<MessageType::kUnsubscribe>;

/// 0x33, server -> client, binary: u64 first_row_seq, u16 column_count, u16 row_count,
/// u32 reserved, then row_count * column_count float64, row-major.
struct Telemetry {
  static constexpr MessageType kType = MessageType::kTelemetry;
  /// Row sequence number of the first row; row i has firstRowSeq + i.
  std::uint64_t firstRowSeq = 0;
  std::uint16_t columnCount = 0;
  std::uint16_t rowCount = 0;
  /// rowCount * columnCount values, row-major.
  std::vector<double> values;

  std::span<const double> row(std::size_t i) const {
    return std::span<const double>(values).subspan(i * columnCount, columnCount);
  }

  std::optional<LinkError> check() const;
  Bytes encodePayload() const;
  Bytes encode(std::uint32_t sequence) const;
  static Decoded<Telemetry> decodePayload(ByteView payload);
  static Decoded<Telemetry> decode(const Frame& frame);
  /// Bitwise equality of the values (NaN == NaN with the same bits).
  bool operator==(const Telemetry& other) const;
};

}  // namespace fivebar::link
