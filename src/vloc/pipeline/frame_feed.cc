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
  }
  return "unknown";
}

FedFrame FrameFeed::Read(size_t index) {
  FedFrame fed;
  fed.frame.index = index;
  fed.frame.timestamp_s = sequence_.timestamp_s(index);
  if (last_timestamp_s_ && !(fed.frame.timestamp_s > *last_timestamp_s_)) {
    char line[160];
    std::snprintf(line, sizeof(line),
                  "frame %zu: timestamp %.6f s is not after the previous frame's %.6f s; skipped",
                  index, fed.frame.timestamp_s, *last_timestamp_s_);
    fed.status = FeedStatus::kOutOfOrder;
    fed.problem = line;
    ++counts_.out_of_order;
    return fed;
  }
  last_timestamp_s_ = fed.frame.timestamp_s;
  Result<Frame> frame = sequence_.LoadFrame(index);
  if (!frame.ok()) {
    fed.status = FeedStatus::kUnreadable;
    fed.problem = "frame " + std::to_string(index) + ": " + frame.status().message();
    ++counts_.unreadable;
    return fed;
  }
  fed.frame = std::move(frame).value();
  return fed;
}

}  // namespace vloc::pipeline
