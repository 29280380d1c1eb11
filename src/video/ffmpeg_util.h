#pragma once
// RAII, non-copyable owners for FFmpeg objects and error-message helpers
// (internal to the video module).
extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/avutil.h>
#include <libavutil/dict.h>
#include <libswscale/swscale.h>
}

#include <memory>
#include <string>

namespace coplanar::ffmpeg {

struct FormatInputDeleter {
  void operator()(AVFormatContext* c) const { avformat_close_input(&c); }
};
// An output context; closes its AVIOContext when one is open.
struct FormatOutputDeleter {
  void operator()(AVFormatContext* c) const {
    if (c->pb && !(c->oformat->flags & AVFMT_NOFILE)) avio_closep(&c->pb);
    avformat_free_context(c);
  }
};
struct CodecContextDeleter {
  void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
struct FrameDeleter {
  void operator()(AVFrame* f) const { av_frame_free(&f); }
};
struct PacketDeleter {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
struct SwsDeleter {
  void operator()(SwsContext* s) const { sws_freeContext(s); }
};

using InputFormatPtr = std::unique_ptr<AVFormatContext, FormatInputDeleter>;
using OutputFormatPtr = std::unique_ptr<AVFormatContext, FormatOutputDeleter>;
using CodecContextPtr = std::unique_ptr<AVCodecContext, CodecContextDeleter>;
using FramePtr = std::unique_ptr<AVFrame, FrameDeleter>;
using PacketPtr = std::unique_ptr<AVPacket, PacketDeleter>;
using SwsPtr = std::unique_ptr<SwsContext, SwsDeleter>;

// An AVDictionary of options, freed on scope exit.
class Dictionary {
 public:
  Dictionary() = default;
  ~Dictionary() { av_dict_free(&dict_); }
  Dictionary(const Dictionary&) = delete;
  Dictionary& operator=(const Dictionary&) = delete;
  void Set(const std::string& key, const std::string& value) {
    av_dict_set(&dict_, key.c_str(), value.c_str(), 0);
  }
  AVDictionary** get() { return &dict_; }
  int count() const { return av_dict_count(dict_); }
  // Keys FFmpeg did not consume, comma-separated.
  std::string Leftover() const {
    std::string keys;
    const AVDictionaryEntry* e = nullptr;
    while ((e = av_dict_get(dict_, "", e, AV_DICT_IGNORE_SUFFIX))) {
      if (!keys.empty()) keys += ",";
      keys += e->key;
    }
    return keys;
  }

 private:
  AVDictionary* dict_ = nullptr;
};

// av_strerror as a std::string.
inline std::string ErrorText(int error) {
  char buffer[AV_ERROR_MAX_STRING_SIZE] = {0};
  if (av_strerror(error, buffer, sizeof(buffer)) < 0) {
    return "FFmpeg error " + std::to_string(error);
  }
  return buffer;
}

inline FramePtr AllocFrame() { return FramePtr(av_frame_alloc()); }
inline PacketPtr AllocPacket() { return PacketPtr(av_packet_alloc()); }

// Silences FFmpeg's own console log below errors once per process (our
// messages name the file instead); COPLANAR_FFMPEG_LOG=1 keeps it verbose.
void QuietLog();

}  // namespace coplanar::ffmpeg
