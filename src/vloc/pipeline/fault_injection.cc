#include "vloc/pipeline/fault_injection.h"

#include "vloc/util/file.h"

namespace vloc::pipeline {
namespace {

constexpr FaultKind kKinds[] = {
    FaultKind::kBlack,      FaultKind::kOverexposed,  FaultKind::kFrozen,   FaultKind::kDrop,
    FaultKind::kUnreadable, FaultKind::kMissing,      FaultKind::kMissingRight,
    FaultKind::kTimeJump,   FaultKind::kTimeBack,     FaultKind::kInterrupt, FaultKind::kFatal,
    FaultKind::kSlowAligner};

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
                 "missing-right, time-jump, time-back, interrupt, fatal or slow-aligner)");
  }
  if (fault.kind == FaultKind::kSlowAligner) {
    if (colon != std::string::npos) return error("slow-aligner takes no frames");
    if (!has_value) fault.value = 10.0;
    if (!(fault.value >= 1.0)) return error("the slow-down factor must be >= 1");
    return fault;
  }
  if (colon == std::string::npos) return error("no frames (KIND:N or KIND:A-B)");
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
    if (fault.kind == kind && fault.kind != FaultKind::kSlowAligner && fault.Covers(index)) {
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

void MakeBlack(cv::Mat* image) { image->setTo(cv::Scalar::all(0)); }

void MakeOverexposed(cv::Mat* image) { image->convertTo(*image, -1, 3.0, 128.0); }

}  // namespace vloc::pipeline
