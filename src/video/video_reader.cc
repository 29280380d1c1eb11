#include "coplanar/video/video_reader.h"

#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <exception>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <thread>
#include <vector>

#include "bgr_converter.h"
#include "coplanar/core/error.h"
#include "coplanar/core/progress.h"
#include "ffmpeg_util.h"
#include "frame_pixels_source.h"

extern "C" {
#include <libavutil/cpu.h>
#include <libavutil/display.h>
#include <libavutil/imgutils.h>
#include <libavutil/pixdesc.h>
}

namespace coplanar {

namespace ffmpeg {
void QuietLog() {
  static std::once_flag once;
  std::call_once(once, [] {
    const char* env = std::getenv("COPLANAR_FFMPEG_LOG");
    av_log_set_level(env && *env && *env != '0' ? AV_LOG_INFO : AV_LOG_FATAL);
  });
}
}  // namespace ffmpeg

namespace {

// Clockwise rotation in degrees (0, 90, 180, 270) that makes the stored
// frames upright, from the stream's display matrix (as ffmpeg's autorotate).
int StreamRotation(const AVStream* stream) {
  const uint8_t* matrix = nullptr;
#if LIBAVFORMAT_VERSION_MAJOR >= 61
  const AVPacketSideData* sd = av_packet_side_data_get(
      stream->codecpar->coded_side_data, stream->codecpar->nb_coded_side_data,
      AV_PKT_DATA_DISPLAYMATRIX);
  if (sd && sd->size >= 9 * sizeof(int32_t)) matrix = sd->data;
#else
  size_t size = 0;
  matrix = av_stream_get_side_data(stream, AV_PKT_DATA_DISPLAYMATRIX, &size);
  if (size < 9 * sizeof(int32_t)) matrix = nullptr;
#endif
  if (!matrix) return 0;
  double angle =
      av_display_rotation_get(reinterpret_cast<const int32_t*>(matrix));
  if (std::isnan(angle)) return 0;
  long theta = std::lround(-angle);
  theta = ((theta % 360) + 360) % 360;
  // Snap to the nearest quarter turn.
  int quarter = static_cast<int>(std::lround(theta / 90.0)) % 4;
  return quarter * 90;
}

}  // namespace

struct VideoReader::Impl {
  std::string path;
  VideoReaderOptions options;
  ffmpeg::InputFormatPtr format;
  ffmpeg::CodecContextPtr codec;
  ffmpeg::FramePtr frame;
  ffmpeg::PacketPtr packet;
  std::shared_ptr<BgrConverter> converter;  // made by Open()
  AVStream* stream = nullptr;
  int stream_index = -1;
  int coded_width = 0, coded_height = 0;
  int rotation = 0;
  double fps = 0.0;
  long frame_count = -1;
  bool exact_count = false;  // frame_count from the container's index
  double duration_s = 0.0;
  int64_t start_pts = AV_NOPTS_VALUE;
  double last_time_s = -1.0;
  int frames_read = 0;     // returned by Read()
  int frames_decoded = 0;  // produced by the decoder
  std::atomic<int> decode_errors{0};
  bool draining = false;
  bool finished = false;
  bool truncated = false;
  // Prefetch: a background thread decodes up to options.prefetch_frames
  // frames ahead while the caller converts and uses the current one, so the
  // YUV->BGR conversion overlaps decoding instead of stalling it.
  std::mutex queue_mutex;
  std::condition_variable queue_changed;
  std::deque<ffmpeg::FramePtr> queue;
  bool producer_done = false;
  bool stop_producer = false;
  std::exception_ptr producer_error;
  std::thread producer;  // started by the first Read()

  [[noreturn]] void Fail(const std::string& problem) const {
    ThrowInputError(path, problem);
  }

  void Open() {
    ffmpeg::QuietLog();
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) {
      Fail(errno == ENOENT ? "no such file" : "cannot open file");
    }
    if (S_ISDIR(st.st_mode)) Fail("is a folder, not a video file");
    if (st.st_size == 0) Fail("empty file (0 bytes), not a video");

    AVFormatContext* raw = nullptr;
    int r = avformat_open_input(&raw, path.c_str(), nullptr, nullptr);
    if (r < 0) {
      Fail(r == AVERROR_INVALIDDATA
               ? "not a video FFmpeg can read (unknown format, or a corrupt or "
                 "truncated file)"
               : "cannot open video: " + ffmpeg::ErrorText(r));
    }
    format.reset(raw);
    r = avformat_find_stream_info(format.get(), nullptr);
    if (r < 0) {
      Fail("cannot read stream information (corrupt or truncated file?): " +
           ffmpeg::ErrorText(r));
    }

    const AVCodec* decoder = nullptr;
    stream_index = av_find_best_stream(format.get(), AVMEDIA_TYPE_VIDEO, -1, -1,
                                       &decoder, 0);
    if (stream_index == AVERROR_STREAM_NOT_FOUND) Fail("no video stream");
    if (stream_index < 0 || !decoder) {
      Fail("no decoder for the video stream in this FFmpeg build");
    }
    stream = format->streams[stream_index];
    for (unsigned i = 0; i < format->nb_streams; ++i) {
      if (static_cast<int>(i) != stream_index) {
        format->streams[i]->discard = AVDISCARD_ALL;
      }
    }
    codec.reset(avcodec_alloc_context3(decoder));
    if (!codec) Fail("out of memory allocating the decoder");
    r = avcodec_parameters_to_context(codec.get(), stream->codecpar);
    if (r < 0) Fail("bad codec parameters: " + ffmpeg::ErrorText(r));
    // Automatic (0) with prefetching: one decoder thread per core, not
    // FFmpeg's cores + 1. The prefetch thread and the caller's conversion
    // take the extra one's place (measured on 2 cores: 7 % faster).
    codec->thread_count = options.threads == 0 && options.prefetch_frames > 0
                              ? av_cpu_count()
                              : options.threads;
    codec->thread_type = FF_THREAD_FRAME | FF_THREAD_SLICE;
    codec->pkt_timebase = stream->time_base;
    r = avcodec_open2(codec.get(), decoder, nullptr);
    if (r < 0) {
      Fail(std::string("cannot open the ") + decoder->name +
           " decoder: " + ffmpeg::ErrorText(r));
    }
    coded_width = codec->width;
    coded_height = codec->height;
    if (coded_width <= 0 || coded_height <= 0) {
      Fail("video stream has no frame size (corrupt or truncated file)");
    }
    AVRational rate = av_guess_frame_rate(format.get(), stream, nullptr);
    if (rate.num > 0 && rate.den > 0) fps = av_q2d(rate);
    if (stream->duration != AV_NOPTS_VALUE && stream->duration > 0) {
      duration_s = stream->duration * av_q2d(stream->time_base);
    } else if (format->duration != AV_NOPTS_VALUE && format->duration > 0) {
      duration_s = format->duration / static_cast<double>(AV_TIME_BASE);
    }
    if (stream->nb_frames > 0) {
      frame_count = static_cast<long>(stream->nb_frames);
      exact_count = true;
    } else if (duration_s > 0 && fps > 0) {
      frame_count = std::lround(duration_s * fps);
    }
    if (stream->start_time != AV_NOPTS_VALUE) start_pts = stream->start_time;
    rotation = options.apply_rotation ? StreamRotation(stream) : 0;
    converter = std::make_shared<BgrConverter>(path, rotation);
    frame = ffmpeg::AllocFrame();
    packet = ffmpeg::AllocPacket();
    if (!frame || !packet) Fail("out of memory allocating frames");
  }

  double FrameTime() {
    int64_t pts = frame->best_effort_timestamp;
    if (pts == AV_NOPTS_VALUE) pts = frame->pts;
    double t;
    if (pts == AV_NOPTS_VALUE) {
      t = last_time_s < 0 ? 0.0 : last_time_s + (fps > 0 ? 1.0 / fps : 0.0);
    } else {
      if (start_pts == AV_NOPTS_VALUE) start_pts = pts;
      t = (pts - start_pts) * av_q2d(stream->time_base);
    }
    last_time_s = t;
    return t;
  }

  // At the end of the stream: the index promised more frames than decoded
  // (a cut-off or damaged file).
  void CheckComplete() {
    if (!exact_count || frames_decoded >= frame_count) return;
    truncated = true;
    const std::string what =
        "truncated or damaged video: " + std::to_string(frames_decoded) +
        " of the container's " + std::to_string(frame_count) + " frames decode";
    if (frame_count - frames_decoded > options.truncated_tolerance_frames &&
        !options.allow_truncated) {
      Fail(what + " (--allow-truncated reads what decodes)");
    }
    Warn(path + ": " + what);
  }

  void NoteDecodeError(int error) {
    if (decode_errors++ == 0) {
      Warn(path + ": corrupt video data skipped (" + ffmpeg::ErrorText(error) +
           "); later errors are counted silently");
    }
  }

  ~Impl() {
    if (producer.joinable()) {
      {
        std::lock_guard<std::mutex> lock(queue_mutex);
        stop_producer = true;
      }
      queue_changed.notify_all();
      producer.join();
    }
  }

  bool Read(VideoFrame* out) {
    if (options.prefetch_frames <= 0) {
      if (!DecodeNext(frame.get())) return false;
      Deliver(out);
      return true;
    }
    if (!producer.joinable() && !producer_done) {
      producer = std::thread([this] { Produce(); });
    }
    ffmpeg::FramePtr next;
    {
      std::unique_lock<std::mutex> lock(queue_mutex);
      queue_changed.wait(lock, [&] { return !queue.empty() || producer_done; });
      if (queue.empty()) {
        if (producer_error) {
          std::exception_ptr error = producer_error;
          producer_error = nullptr;
          std::rethrow_exception(error);
        }
        return false;
      }
      next = std::move(queue.front());
      queue.pop_front();
    }
    queue_changed.notify_all();
    av_frame_unref(frame.get());
    av_frame_move_ref(frame.get(), next.get());
    Deliver(out);
    return true;
  }

  // Converts the decoded `frame` into `out` (or hands it to out->pixels)
  // and stamps it.
  void Deliver(VideoFrame* out) {
    if (options.bgr_on_demand) {
      KeepForPixels(&out->pixels);
    } else {
      converter->Convert(frame.get(), &out->bgr);
    }
    out->index = frames_read++;
    out->time_s = FrameTime();
    av_frame_unref(frame.get());
  }

  // Moves the decoded `frame` into `pixels` (its tiles all unconverted),
  // reusing its buffers when no one else holds them.
  void KeepForPixels(FramePixels* pixels) {
    std::shared_ptr<FramePixels::Source>& source = pixels->source_;
    if (!source || source.use_count() > 1) {
      source = std::make_shared<FramePixels::Source>();
      source->frame = ffmpeg::AllocFrame();
      if (!source->frame) Fail("out of memory allocating frames");
    }
    FramePixels::Source& s = *source;
    av_frame_unref(s.frame.get());
    av_frame_move_ref(s.frame.get(), frame.get());
    s.converter = converter;
    const int w = s.frame->width, h = s.frame->height;
    if (converter->CanConvertRegions(s.frame.get())) {
      using Source = FramePixels::Source;
      s.tiles_x = (w + Source::kTileWidth - 1) / Source::kTileWidth;
      s.tiles =
          s.tiles_x * ((h + Source::kTileHeight - 1) / Source::kTileHeight);
      s.done.assign(static_cast<size_t>(s.tiles), 0);
      cv::Mat& bgr = pixels->bgr_;
      if (bgr.u && bgr.u->refcount > 1) bgr.release();
      bgr.create(h, w, CV_8UC3);
    } else {
      s.tiles_x = s.tiles = 0;
      s.done.clear();
    }
    s.done_tiles = 0;
    s.all_done = false;
    pixels->converted_px_ = 0;
  }

  // The prefetch thread: decodes into the queue until the end, an error
  // (handed to Read()) or the reader's destruction.
  void Produce() {
    try {
      for (;;) {
        ffmpeg::FramePtr decoded = ffmpeg::AllocFrame();
        if (!decoded) Fail("out of memory allocating frames");
        const bool more = DecodeNext(decoded.get());
        std::unique_lock<std::mutex> lock(queue_mutex);
        if (!more) break;
        queue_changed.wait(lock, [&] {
          return stop_producer ||
                 static_cast<int>(queue.size()) < options.prefetch_frames;
        });
        if (stop_producer) break;
        queue.push_back(std::move(decoded));
        lock.unlock();
        queue_changed.notify_all();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(queue_mutex);
      producer_error = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(queue_mutex);
      producer_done = true;
    }
    queue_changed.notify_all();
  }

  // Decodes the next frame into `into`; false at the end of the stream.
  bool DecodeNext(AVFrame* into) {
    if (finished) return false;
    for (;;) {
      int r = avcodec_receive_frame(codec.get(), into);
      if (r == 0) {
        ++frames_decoded;
        return true;
      }
      if (r == AVERROR_EOF) {
        finished = true;
        if (frames_decoded == 0) {
          Fail("no video frame could be decoded (corrupt or truncated file)");
        }
        CheckComplete();
        return false;
      }
      if (r != AVERROR(EAGAIN)) {
        NoteDecodeError(r);
        if (draining && decode_errors > 1000) {
          finished = true;
          CheckComplete();
          return false;
        }
        continue;
      }
      if (draining) {  // EAGAIN while draining: decoder is done
        finished = true;
        if (frames_decoded == 0) Fail("no video frame could be decoded");
        CheckComplete();
        return false;
      }
      r = av_read_frame(format.get(), packet.get());
      if (r == AVERROR_EOF) {
        avcodec_send_packet(codec.get(), nullptr);
        draining = true;
        continue;
      }
      if (r < 0) {
        if (r == AVERROR(EAGAIN)) continue;
        Fail("read error after " + std::to_string(frames_decoded) +
             " frames (truncated or corrupt file): " + ffmpeg::ErrorText(r));
      }
      if (packet->stream_index != stream_index) {
        av_packet_unref(packet.get());
        continue;
      }
      r = avcodec_send_packet(codec.get(), packet.get());
      av_packet_unref(packet.get());
      if (r < 0 && r != AVERROR(EAGAIN)) NoteDecodeError(r);
    }
  }
};

VideoReader::VideoReader(const std::string& path,
                         const VideoReaderOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->options = options;
  impl_->Open();
}

VideoReader::~VideoReader() = default;
VideoReader::VideoReader(VideoReader&&) noexcept = default;
VideoReader& VideoReader::operator=(VideoReader&&) noexcept = default;

bool VideoReader::Read(VideoFrame* frame) {
  ThrowIfInterrupted();  // SIGINT/SIGTERM: stop at the next frame
  return impl_->Read(frame);
}

int VideoReader::width() const {
  return impl_->rotation % 180 ? impl_->coded_height : impl_->coded_width;
}
int VideoReader::height() const {
  return impl_->rotation % 180 ? impl_->coded_width : impl_->coded_height;
}
double VideoReader::fps() const { return impl_->fps; }
long VideoReader::frame_count() const { return impl_->frame_count; }
double VideoReader::duration_s() const { return impl_->duration_s; }
int VideoReader::rotation_deg() const { return impl_->rotation; }
std::string VideoReader::codec_name() const {
  return impl_->codec->codec ? impl_->codec->codec->name : "unknown";
}
int VideoReader::frames_read() const { return impl_->frames_read; }
int VideoReader::decode_errors() const { return impl_->decode_errors; }
bool VideoReader::truncated() const { return impl_->truncated; }
const std::string& VideoReader::path() const { return impl_->path; }

}  // namespace coplanar
