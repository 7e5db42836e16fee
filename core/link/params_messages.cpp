#include "core/link/params_messages.hpp"

#include "core/link/json_object_reader.hpp"
#include "core/link/json_text.hpp"
#include "core/link/message_codec.hpp"

namespace fivebar::link {

namespace {

using detail::badPayload;
using Json = nlohmann::json;

std::string payloadName(MessageType type) {
  return std::string(messageTypeName(type)) + " payload";
}

}  // namespace

// ---- SET_PARAMS ----

std::optional<LinkError> SetParams::check() const {
  if (json.size() > kMaxPayloadSize) {
    return badPayload(kType, "expected at most " + std::to_string(kMaxPayloadSize) +
                                 " bytes of JSON, got " + std::to_string(json.size()));
  }
  Decoded<Json> parsed = parseJsonObject(json, payloadName(kType));
  if (!parsed) return parsed.error();
  return std::nullopt;
}

Bytes SetParams::encodePayload() const {
  detail::throwIfInvalid(check());
  return Bytes(json.begin(), json.end());
}

Bytes SetParams::encode(std::uint32_t sequence) const {
  return detail::encodeMessageFrame(*this, sequence);
}

Decoded<SetParams> SetParams::decodePayload(ByteView payload) {
  return detail::checked(SetParams{std::string(asText(payload))});
}

Decoded<SetParams> SetParams::decode(const Frame& frame) {
  return detail::decodeMessageFrame<SetParams>(frame);
}

// ---- PARAMS_ACCEPTED ----

std::optional<LinkError> ParamsAccepted::check() const {
  return detail::checkHash(kType, "hash", hash);
}

Bytes ParamsAccepted::encodePayload() const {
  detail::throwIfInvalid(check());
  Bytes out;
  ByteWriter w(out);
  w.u32(requestSeq);
  w.u64(appliedCycle);
  w.text(hash);
  return out;
}

Bytes ParamsAccepted::encode(std::uint32_t sequence) const {
  return detail::encodeMessageFrame(*this, sequence);
}

Decoded<ParamsAccepted> ParamsAccepted::decodePayload(ByteView payload) {
  if (auto e = detail::expectSize(kType, payload, 12 + kHashHexDigits)) return *e;
  ByteReader r(payload);
  ParamsAccepted m;
  r.u32(m.requestSeq);
  r.u64(m.appliedCycle);
  m.hash = std::string(asText(r.rest()));
  return detail::checked(std::move(m));
}

Decoded<ParamsAccepted> ParamsAccepted::decode(const Frame& frame) {
  return detail::decodeMessageFrame<ParamsAccepted>(frame);
}

// ---- PARAMS_REJECTED ----

std::optional<LinkError> ParamsRejected::check() const {
  if (violations.empty() || violations.size() > kMaxViolations) {
    return badPayload(kType, "field 'violations' expected 1.." + std::to_string(kMaxViolations) +
                                 " items, got " + std::to_string(violations.size()));
  }
  for (const ParamViolation& v : violations) {
    if (auto e = detail::checkText(kType, "field", v.field, 0, kMaxViolationTextBytes)) return e;
    if (auto e = detail::checkText(kType, "bound", v.bound, 0, kMaxViolationTextBytes)) return e;
    if (auto e = detail::checkText(kType, "message", v.message, 1, kMaxViolationTextBytes)) {
      return e;
    }
    if (auto e = detail::checkText(kType, "value", v.value, 1, kMaxViolationTextBytes)) return e;
    Decoded<Json> value = parseJsonStrict(v.value, payloadName(kType) + ", field 'value'");
    if (!value) return value.error();
    if (dumpJson(value.value()) != v.value) {
      return badPayload(kType, "field 'value' expected compact JSON text (" +
                                   dumpJson(value.value()) + "), got '" + v.value + "'");
    }
  }
  return std::nullopt;
}

Bytes ParamsRejected::encodePayload() const {
  detail::throwIfInvalid(check());
  Json list = Json::array();
  for (const ParamViolation& v : violations) {
    list.push_back(Json{{"field", v.field},
                        {"bound", v.bound},
                        {"value", Json::parse(v.value, nullptr, false)},
                        {"message", v.message}});
  }
  const std::string text = dumpJson(Json{{"request_seq", requestSeq}, {"violations", list}});
  return Bytes(text.begin(), text.end());
}

Bytes ParamsRejected::encode(std::uint32_t sequence) const {
  return detail::encodeMessageFrame(*this, sequence);
}

Decoded<ParamsRejected> ParamsRejected::decodePayload(ByteView payload) {
  const std::string what = payloadName(kType);
  Decoded<Json> json = parseJsonObject(asText(payload), what);
  if (!json) return json.error();
  JsonObjectReader r(json.value(), what);
  ParamsRejected m;
  std::uint64_t requestSeq = 0;
  r.integer("request_seq", requestSeq, 0, 0xFFFFFFFFu);
  const Json* list = r.any("violations");
  if (!r.ok()) return *r.error();
  if (!list->is_array() || list->empty() || list->size() > kMaxViolations) {
    return badPayload(kType, "field 'violations' expected an array of 1.." +
                                 std::to_string(kMaxViolations) + " objects, got " +
                                 (list->is_array() ? std::to_string(list->size()) + " items"
                                                   : std::string(list->type_name())));
  }
  for (std::size_t i = 0; i < list->size(); ++i) {
    const Json& item = (*list)[i];
    const std::string itemWhat = what + ", violations[" + std::to_string(i) + "]";
    if (!item.is_object()) {
      return badPayload(kType, "violations[" + std::to_string(i) + "] expected an object, got " +
                                   item.type_name());
    }
    JsonObjectReader ir(item, itemWhat);
    ParamViolation v;
    ir.text("field", v.field, 0, kMaxViolationTextBytes);
    ir.text("bound", v.bound, 0, kMaxViolationTextBytes);
    ir.text("message", v.message, 1, kMaxViolationTextBytes);
    const Json* value = ir.any("value");
    if (!ir.ok()) return *ir.error();
    v.value = dumpJson(*value);
    m.violations.push_back(std::move(v));
  }
  m.requestSeq = static_cast<std::uint32_t>(requestSeq);
  return detail::checked(std::move(m));
}

Decoded<ParamsRejected> ParamsRejected::decode(const Frame& frame) {
  return detail::decodeMessageFrame<ParamsRejected>(frame);
}

// ---- PARAMS ----

std::optional<LinkError> Params::check() const {
  if (auto e = detail::checkHash(kType, "hash", hash)) return e;
  if (json.size() > kMaxPayloadSize - 4 - kHashHexDigits) {
    return badPayload(kType, "expected at most " +
                                 std::to_string(kMaxPayloadSize - 4 - kHashHexDigits) +
                                 " bytes of JSON, got " + std::to_string(json.size()));
  }
  Decoded<Json> parsed = parseJsonObject(json, payloadName(kType) + ", field 'json'");
  if (!parsed) return parsed.error();
  return std::nullopt;
}

Bytes Params::encodePayload() const {
  detail::throwIfInvalid(check());
  Bytes out;
  ByteWriter w(out);
  w.u32(requestSeq);
  w.text(hash);
  w.text(json);
  return out;
}

Bytes Params::encode(std::uint32_t sequence) const {
  return detail::encodeMessageFrame(*this, sequence);
}

Decoded<Params> Params::decodePayload(ByteView payload) {
  if (auto e = detail::expectSizeIn(kType, payload, 4 + kHashHexDigits, kMaxPayloadSize)) {
    return *e;
  }
  ByteReader r(payload);
  Params m;
  ByteView hash;
  r.u32(m.requestSeq);
  r.bytes(kHashHexDigits, hash);
  m.hash = std::string(asText(hash));
  m.json = std::string(asText(r.rest()));
  return detail::checked(std::move(m));
}

Decoded<Params> Params::decode(const Frame& frame) {
  return detail::decodeMessageFrame<Params>(frame);
}

}  // namespace fivebar::link
