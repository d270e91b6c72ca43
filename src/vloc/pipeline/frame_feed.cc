#include "vloc/pipeline/frame_feed.h"

#include <cstdio>

namespace vloc::pipeline {

const char* FeedStatusName(FeedStatus status) {
  switch (status) {
    case FeedStatus::kFrame:
      return "frame";
    case FeedStatus::kUnreadable:
      return "unreadable";
    case FeedStatus::kOutOfOrder:
      return "out_of_order";
    case FeedStatus::kDropped:
      return "dropped";
  }
  return "unknown";
}

bool FedFrame::Injected(FaultKind kind) const {
  for (const FaultKind k : injected) {
    if (k == kind) return true;
  }
  return false;
}

std::optional<std::string> FrameFeed::InjectedReadFailure(size_t index, FedFrame* fed) const {
  const FrameRecord& record = sequence_.frame_record(index);
  if (faults_.Has(FaultKind::kMissing, index)) {
    fed->injected.push_back(FaultKind::kMissing);
    return record.left_path + ": image not found (injected)";
  }
  if (faults_.Has(FaultKind::kUnreadable, index)) {
    fed->injected.push_back(FaultKind::kUnreadable);
    return record.left_path + ": cannot decode the image (injected)";
  }
  if (faults_.Has(FaultKind::kMissingRight, index) && sequence_.sensor() != SensorType::kMono) {
    fed->injected.push_back(FaultKind::kMissingRight);
    const std::string& path =
        sequence_.sensor() == SensorType::kStereo ? record.right_path : record.depth_path;
    return path + ": image not found (injected)";
  }
  return std::nullopt;
}

void FrameFeed::ApplyImageFaults(FedFrame* fed) {
  Frame& frame = fed->frame;
  const size_t index = frame.index;
  if (faults_.Has(FaultKind::kFrozen, index) && !last_images_.left.empty()) {
    fed->injected.push_back(FaultKind::kFrozen);
    frame.left = last_images_.left.clone();
    frame.right = last_images_.right.clone();
    frame.depth = last_images_.depth.clone();
  } else {
    last_images_.left = frame.left.clone();
    last_images_.right = frame.right.clone();
    last_images_.depth = frame.depth.clone();
  }
  if (faults_.Has(FaultKind::kBlack, index)) {
    fed->injected.push_back(FaultKind::kBlack);
    MakeBlack(&frame.left);
    if (!frame.right.empty()) MakeBlack(&frame.right);
  }
  if (faults_.Has(FaultKind::kOverexposed, index)) {
    fed->injected.push_back(FaultKind::kOverexposed);
    MakeOverexposed(&frame.left);
    if (!frame.right.empty()) MakeOverexposed(&frame.right);
  }
}

FedFrame FrameFeed::Read(size_t index) {
  FedFrame fed;
  ReadInto(index, &fed);
  for (const FaultKind kind : fed.injected) ++counts_.injected[FaultKindName(kind)];
  return fed;
}

void FrameFeed::ReadInto(size_t index, FedFrame* fed) {
  fed->frame.index = index;
  fed->frame.timestamp_s = sequence_.timestamp_s(index) + faults_.TimeOffset(index);
  // time-jump marks the frame it starts at; the frames after it only carry its offset.
  for (const FaultKind kind : {FaultKind::kTimeJump, FaultKind::kTimeBack, FaultKind::kInterrupt,
                               FaultKind::kFatal}) {
    if (faults_.Has(kind, index)) fed->injected.push_back(kind);
  }
  if (faults_.Has(FaultKind::kDrop, index)) {
    fed->injected.push_back(FaultKind::kDrop);
    fed->status = FeedStatus::kDropped;
    fed->problem = "frame " + std::to_string(index) + ": dropped (injected)";
    ++counts_.dropped;
    return;
  }
  if (last_timestamp_s_ && !(fed->frame.timestamp_s > *last_timestamp_s_)) {
    char line[160];
    std::snprintf(line, sizeof(line),
                  "frame %zu: timestamp %.6f s is not after the previous frame's %.6f s; skipped",
                  index, fed->frame.timestamp_s, *last_timestamp_s_);
    fed->status = FeedStatus::kOutOfOrder;
    fed->problem = line;
    ++counts_.out_of_order;
    return;
  }
  last_timestamp_s_ = fed->frame.timestamp_s;
  std::optional<std::string> failure = InjectedReadFailure(index, fed);
  if (!failure) {
    Result<Frame> frame = sequence_.LoadFrame(index);
    if (frame.ok()) {
      const double timestamp_s = fed->frame.timestamp_s;
      fed->frame = std::move(frame).value();
      fed->frame.timestamp_s = timestamp_s;
      ApplyImageFaults(fed);
      return;
    }
    failure = frame.status().message();
  }
  fed->status = FeedStatus::kUnreadable;
  fed->problem = "frame " + std::to_string(index) + ": " + *failure;
  ++counts_.unreadable;
}

}  // namespace vloc::pipeline
