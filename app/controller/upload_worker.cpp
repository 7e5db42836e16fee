#include "app/controller/upload_worker.hpp"

#include <cmath>
#include <exception>
#include <new>

#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/common/sha256.hpp"
#include "core/control/trajectory.hpp"
#include "core/link/canonical_json.hpp"
#include "core/params/param_json.hpp"

namespace fivebar::controller {

using link::ParamViolation;

namespace {

std::string jsonValue(const std::string& v) {
  if (!v.empty() && nlohmann::json::accept(v)) return nlohmann::json::parse(v).dump();
  return nlohmann::json(v).dump();
}

std::string num(double v) {
  return nlohmann::json(v).dump();
}

/// The checks on the raw JSON, before the engine reads the set: no file named, bounded size.
std::vector<ParamViolation> checkShape(const nlohmann::json& j) {
  std::vector<ParamViolation> out;
  if (!j.is_object()) return out;  // the engine's reader names this
  const auto sc = j.find("scenario");
  if (sc == j.end() || !sc->is_object()) return out;
  if (const auto file = sc->find("file"); file != sc->end()) {
    const bool empty = file->is_null() || (file->is_string() && file->get<std::string>().empty());
    if (!empty) {
      out.push_back({"scenario.file", "empty (inline the scenario: start and segments)",
                     file->dump(),
                     "expected no scenario.file in an upload (the controller never opens a path "
                     "named by a client; inline the scenario before uploading), got " +
                         file->dump()});
    }
  }
  if (const auto seg = sc->find("segments"); seg != sc->end() && seg->is_array()) {
    if (seg->size() > kMaxUploadSegments) {
      out.push_back({"scenario.segments",
                     "at most " + std::to_string(kMaxUploadSegments) +
                         " segments (the controller's upload budget)",
                     std::to_string(seg->size()),
                     "expected at most " + std::to_string(kMaxUploadSegments) +
                         " scenario segments in an upload, got " + std::to_string(seg->size())});
    }
  }
  return out;
}

/// The controller's own values a set must keep (Ts, the plant behind it).
void checkFixed(const ParamSet& p, const UploadRules& rules, std::vector<ParamViolation>& out) {
  if (std::abs(p.controller.Ts - rules.Ts) > 1e-12) {
    out.push_back({"controller.Ts", "= " + num(rules.Ts) + " (the controller's sample time)",
                   num(p.controller.Ts),
                   "expected controller.Ts equal to the loop's sample time " + num(rules.Ts) +
                       " s, got " + num(p.controller.Ts)});
  }
  if (!rules.plantType.empty() && name(p.plant.type) != rules.plantType) {
    out.push_back({"plant.type", "= " + rules.plantType + " (the controller's robot)",
                   nlohmann::json(name(p.plant.type)).dump(),
                   "expected plant.type " + rules.plantType +
                       " (the robot behind this controller), got " + name(p.plant.type)});
  }
}

}  // namespace

std::unique_ptr<ActiveSet> makeActiveSet(const ParamSet& p) {
  auto s = std::make_unique<ActiveSet>();
  s->params = p;
  const link::Decoded<std::string> canon = link::canonicalJson(toJson(p).dump());
  if (!canon) throw Error("canonical JSON of the parameter set: " + canon.error().message);
  s->json = canon.value();
  s->hash = sha256Hex(s->json);
  s->controller = std::make_unique<Controller>(p);
  s->trajectory = Trajectory::fromScenario(p.scenario);
  return s;
}

ParamViolation overBudget(std::chrono::milliseconds budget) {
  const std::string ms = std::to_string(budget.count());
  return {"", "validation within " + ms + " ms (the controller's upload budget)", "null",
          "expected the set to be validated within the time budget of " + ms +
              " ms, got a validation that took longer: the set is refused"};
}

UploadVerdict validateUpload(const std::string& json, const UploadRules& rules,
                             std::chrono::steady_clock::time_point deadline) {
  UploadVerdict v;
  auto late = [&] {
    if (std::chrono::steady_clock::now() < deadline) return false;
    v.violations = {overBudget(rules.budget)};
    return true;
  };
  try {
    const nlohmann::json raw = nlohmann::json::parse(json, nullptr, false);
    if (!raw.is_discarded()) {
      v.violations = checkShape(raw);
      if (!v.violations.empty() || late()) return v;
    }
    ParamSet p;
    try {
      p = paramsFromText(json, "SET_PARAMS");
      if (late()) return v;
      Trajectory traj = Trajectory::fromScenario(p.scenario);
      if (late()) return v;
      traj.check(FiveBar(p.robot));
    } catch (const ParamError& e) {
      v.violations.push_back({e.field(), e.bound(), jsonValue(e.value()), e.what()});
      return v;
    }
    if (late()) return v;
    for (auto& violation : rules.envelope.check(p)) {
      if (v.violations.size() < link::kMaxViolations) v.violations.push_back(std::move(violation));
    }
    checkFixed(p, rules, v.violations);
    if (v.violations.size() > link::kMaxViolations) v.violations.resize(link::kMaxViolations);
    if (!v.violations.empty() || late()) return v;
    v.set = makeActiveSet(p);
    // The hash is that of the text the client sent, in canonical form (link section 8.5).
    const link::Decoded<std::string> canon = link::canonicalJson(json);
    if (!canon) throw Error(canon.error().message);
    v.set->json = canon.value();
    v.set->hash = sha256Hex(v.set->json);
    if (late()) v.set.reset();
  } catch (const std::bad_alloc&) {
    v.set.reset();
    v.failure = "validating the set ran out of memory";
  } catch (const std::exception& e) {
    v.set.reset();
    if (v.violations.empty()) {
      v.violations.push_back({"", "a valid parameter set", "null", e.what()});
    }
  }
  return v;
}

UploadWorkers::UploadWorkers(UploadRules rules, std::size_t threads)
    : rules_(std::move(rules)), shared_(std::make_shared<Shared>()) {
  for (std::size_t i = 0; i < std::max<std::size_t>(threads, 1); ++i) {
    threads_.emplace_back(&UploadWorkers::work, shared_, rules_);
  }
  shared_->running = threads_.size();
}

UploadWorkers::~UploadWorkers() {
  if (!stopped_) stop(std::chrono::milliseconds(0));
  for (std::thread& t : threads_) {
    if (t.joinable()) t.detach();
  }
}

std::uint64_t UploadWorkers::submit(std::string json, Clock::time_point now) {
  const std::uint64_t id = nextJob_++;
  {
    std::lock_guard<std::mutex> lock(shared_->mutex);
    shared_->jobs.push_back({id, std::move(json), now + rules_.budget});
  }
  shared_->wake.notify_one();
  return id;
}

std::optional<UploadWorkers::Result> UploadWorkers::poll() {
  std::lock_guard<std::mutex> lock(shared_->mutex);
  if (shared_->results.empty()) return std::nullopt;
  Result r = std::move(shared_->results.front());
  shared_->results.pop_front();
  return r;
}

bool UploadWorkers::stop(std::chrono::milliseconds wait) {
  stopped_ = true;
  {
    std::lock_guard<std::mutex> lock(shared_->mutex);
    shared_->quit = true;
    shared_->jobs.clear();
  }
  shared_->wake.notify_all();
  const auto until = Clock::now() + wait;
  while (true) {
    {
      std::lock_guard<std::mutex> lock(shared_->mutex);
      if (shared_->running == 0) break;
    }
    if (Clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
  return true;
}

void UploadWorkers::work(std::shared_ptr<Shared> shared, UploadRules rules) {
  while (true) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(shared->mutex);
      shared->wake.wait(lock, [&] { return shared->quit || !shared->jobs.empty(); });
      if (shared->quit) {
        --shared->running;
        return;
      }
      job = std::move(shared->jobs.front());
      shared->jobs.pop_front();
      ++shared->busy;
    }
    UploadVerdict verdict = validateUpload(job.json, rules, job.deadline);
    {
      std::lock_guard<std::mutex> lock(shared->mutex);
      --shared->busy;
      if (!shared->quit) shared->results.push_back({job.id, std::move(verdict)});
    }
  }
}

}  // namespace fivebar::controller
