#include "vloc/pipeline/fault_injection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "vloc/util/file.h"

namespace vloc::pipeline {
namespace {

constexpr FaultKind kKinds[] = {
    FaultKind::kBlack,      FaultKind::kOverexposed,  FaultKind::kFrozen,   FaultKind::kDrop,
    FaultKind::kUnreadable, FaultKind::kMissing,      FaultKind::kMissingRight,
    FaultKind::kTimeJump,   FaultKind::kTimeBack,     FaultKind::kInterrupt, FaultKind::kFatal,
    FaultKind::kSlowAligner, FaultKind::kMapHole};

bool ParseIndex(const std::string& text, size_t* index) {
  long long value = 0;
  if (!ParseInt64(text, &value) || value < 0) return false;
  *index = static_cast<size_t>(value);
  return true;
}

Result<Fault> ParseFault(const std::string& item) {
  const auto error = [&item](const std::string& why) {
    return InvalidArgument("--inject: '" + item + "': " + why);
  };
  std::string rest = item;
  Fault fault;
  bool has_value = false;
  const size_t equals = rest.find('=');
  if (equals != std::string::npos) {
    if (!ParseDouble(rest.substr(equals + 1), &fault.value)) return error("the value is not a number");
    has_value = true;
    rest = rest.substr(0, equals);
  }
  const size_t colon = rest.find(':');
  const std::string name = rest.substr(0, colon);
  bool known = false;
  for (const FaultKind kind : kKinds) {
    if (name == FaultKindName(kind)) {
      fault.kind = kind;
      known = true;
    }
  }
  if (!known) {
    return error("unknown fault (expected black, overexposed, frozen, drop, unreadable, missing, "
                 "missing-right, time-jump, time-back, interrupt, fatal, slow-aligner or "
                 "map-hole)");
  }
  if (fault.kind == FaultKind::kSlowAligner) {
    if (colon != std::string::npos) return error("slow-aligner takes no frames");
    if (!has_value) fault.value = 10.0;
    if (!(fault.value >= 1.0)) return error("the slow-down factor must be >= 1");
    return fault;
  }
  if (colon == std::string::npos) return error("no frames (KIND:N or KIND:A-B)");
  // map-hole's indices are the map's keyframes; the checks below hold for them too.
  const std::string frames = rest.substr(colon + 1);
  const size_t dash = frames.find('-');
  if (!ParseIndex(frames.substr(0, dash), &fault.first) ||
      (dash != std::string::npos && !ParseIndex(frames.substr(dash + 1), &fault.last))) {
    return error("frames must be N or A-B with frame indices >= 0");
  }
  if (dash == std::string::npos) fault.last = fault.first;
  if (fault.last < fault.first) return error("the range ends before it starts");
  const bool timed = fault.kind == FaultKind::kTimeJump || fault.kind == FaultKind::kTimeBack;
  if (has_value && !timed) return error("only time-jump, time-back and slow-aligner take =VALUE");
  if (timed && !has_value) fault.value = 1.0;
  if (timed && !(fault.value > 0.0)) return error("the seconds must be > 0");
  const bool one_frame = fault.kind == FaultKind::kTimeJump ||
                         fault.kind == FaultKind::kInterrupt || fault.kind == FaultKind::kFatal;
  if (one_frame && fault.last != fault.first) return error("takes one frame, not a range");
  return fault;
}

}  // namespace

const char* FaultKindName(FaultKind kind) {
  switch (kind) {
    case FaultKind::kBlack:
      return "black";
    case FaultKind::kOverexposed:
      return "overexposed";
    case FaultKind::kFrozen:
      return "frozen";
    case FaultKind::kDrop:
      return "drop";
    case FaultKind::kUnreadable:
      return "unreadable";
    case FaultKind::kMissing:
      return "missing";
    case FaultKind::kMissingRight:
      return "missing-right";
    case FaultKind::kTimeJump:
      return "time-jump";
    case FaultKind::kTimeBack:
      return "time-back";
    case FaultKind::kInterrupt:
      return "interrupt";
    case FaultKind::kFatal:
      return "fatal";
    case FaultKind::kSlowAligner:
      return "slow-aligner";
    case FaultKind::kMapHole:
      return "map-hole";
  }
  return "unknown";
}

Result<FaultPlan> FaultPlan::Parse(const std::string& text) {
  FaultPlan plan;
  for (const std::string& item : SplitFields(text, ",")) {
    VLOC_ASSIGN_OR_RETURN(const Fault fault, ParseFault(item));
    plan.faults.push_back(fault);
  }
  return plan;
}

bool FaultPlan::Has(FaultKind kind, size_t index) const {
  for (const Fault& fault : faults) {
    if (fault.kind == kind && fault.OnFrames() && fault.Covers(index)) {
      return true;
    }
  }
  return false;
}

double FaultPlan::TimeOffset(size_t index) const {
  double offset = 0.0;
  for (const Fault& fault : faults) {
    if (fault.kind == FaultKind::kTimeJump && index >= fault.first) offset += fault.value;
    if (fault.kind == FaultKind::kTimeBack && fault.Covers(index)) offset -= fault.value;
  }
  return offset;
}

double FaultPlan::AlignerSlowdown() const {
  double factor = 1.0;
  for (const Fault& fault : faults) {
    if (fault.kind == FaultKind::kSlowAligner) factor = fault.value;
  }
  return factor;
}

std::vector<Fault> FaultPlan::MapHoles() const {
  std::vector<Fault> holes;
  for (const Fault& fault : faults) {
    if (fault.kind == FaultKind::kMapHole) holes.push_back(fault);
  }
  return holes;
}

std::vector<Fault> FaultPlan::Losses() const {
  std::vector<Fault> losses;
  for (const Fault& fault : faults) {
    if (fault.IsLoss()) losses.push_back(fault);
  }
  return losses;
}

std::string Fault::ToString() const {
  std::ostringstream text;
  text << FaultKindName(kind);
  if (kind != FaultKind::kSlowAligner) {
    text << ':' << first;
    if (last != first) text << '-' << last;
  }
  const bool valued = kind == FaultKind::kTimeJump || kind == FaultKind::kTimeBack ||
                      kind == FaultKind::kSlowAligner;
  if (valued) text << '=' << value;
  return text.str();
}

bool Fault::OnFrames() const { return kind != FaultKind::kSlowAligner && kind != FaultKind::kMapHole; }

bool Fault::IsLoss() const {
  switch (kind) {
    case FaultKind::kBlack:
    case FaultKind::kOverexposed:
    case FaultKind::kFrozen:
    case FaultKind::kDrop:
    case FaultKind::kUnreadable:
    case FaultKind::kMissing:
    case FaultKind::kMissingRight:
    case FaultKind::kTimeJump:
      return true;
    default:
      return false;
  }
}

std::vector<FaultRecovery> MeasureRecovery(const FaultPlan& plan, const std::vector<RunFrame>& frames,
                                           const RecoveryBounds& bounds) {
  std::vector<Fault> losses = plan.Losses();
  std::sort(losses.begin(), losses.end(),
            [](const Fault& a, const Fault& b) { return a.first < b.first; });
  std::vector<FaultRecovery> recoveries;
  for (size_t k = 0; k < losses.size(); ++k) {
    FaultRecovery recovery;
    recovery.fault = losses[k];
    // A time jump's loss is the gap before frame N: N is the first frame after it.
    const size_t after = losses[k].kind == FaultKind::kTimeJump ? losses[k].first : losses[k].last + 1;
    size_t until = std::numeric_limits<size_t>::max();
    for (size_t l = k + 1; l < losses.size(); ++l) until = std::min(until, losses[l].first);
    std::optional<double> first_after_s;
    for (const RunFrame& frame : frames) {
      if (frame.index < after || frame.index >= until) continue;
      if (!first_after_s) first_after_s = frame.timestamp_s;
      if (!frame.map_from_cam) continue;
      if (frame.reference) {
        const Rigid3d error = frame.reference->Inverse() * *frame.map_from_cam;
        const double error_m = (frame.map_from_cam->translation - frame.reference->translation).norm();
        const double error_deg = Eigen::AngleAxisd(error.rotation).angle() * 180.0 / M_PI;
        if (error_m > bounds.max_error_m || error_deg > bounds.max_error_deg) continue;
        recovery.error_m = error_m;
      }
      recovery.recovered = true;
      recovery.frame = frame.index;
      recovery.recovery_s = frame.timestamp_s - *first_after_s;
      break;
    }
    recoveries.push_back(recovery);
  }
  return recoveries;
}

void MakeBlack(cv::Mat* image) { image->setTo(cv::Scalar::all(0)); }

void MakeOverexposed(cv::Mat* image) { image->convertTo(*image, -1, 3.0, 128.0); }

}  // namespace vloc::pipeline
