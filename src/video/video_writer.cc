#include "coplanar/video/video_writer.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>

#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"
#include "coplanar/core/progress.h"
#include "ffmpeg_util.h"

extern "C" {
#include <libavutil/display.h>
#include <libavutil/opt.h>
}

namespace coplanar {

void VideoWriterOptions::Check() const {
  if (crf < 0 || crf > 51) {
    ThrowBadOption("VideoWriterOptions.crf", crf, "must be in 0..51");
  }
  if (preset.empty()) {
    ThrowBadOption("VideoWriterOptions.preset", "''", "must not be empty");
  }
  // x264's presets, checked here so that the message names the flag (the
  // fallback encoders ignore the preset).
  static const char* const kX264Presets[] = {
      "ultrafast", "superfast", "veryfast", "faster",   "fast",
      "medium",    "slow",      "slower",   "veryslow", "placebo"};
  if (codec == "libx264" &&
      std::find(std::begin(kX264Presets), std::end(kX264Presets), preset) ==
          std::end(kX264Presets)) {
    ThrowBadOption("VideoWriterOptions.preset", preset,
                   "not an x264 preset (ultrafast superfast veryfast faster "
                   "fast medium slow slower veryslow placebo)");
  }
  if (threads < 0 || threads > 256) {
    ThrowBadOption("VideoWriterOptions.threads", threads,
                   "must be in 0..256 (0 = automatic)");
  }
  if (rotation_deg % 90 != 0) {
    ThrowBadOption("VideoWriterOptions.rotation_deg", rotation_deg,
                   "must be a multiple of 90 degrees");
  }
}

struct VideoWriter::Impl {
  std::string path;
  VideoWriterOptions options;
  int width = 0, height = 0;
  AVRational rate{0, 1};
  std::unique_ptr<AtomicFile> file;
  ffmpeg::OutputFormatPtr format;
  ffmpeg::CodecContextPtr codec;
  ffmpeg::FramePtr frame;
  ffmpeg::PacketPtr packet;
  ffmpeg::SwsPtr sws;
  AVStream* stream = nullptr;
  std::string encoder;
  long frames = 0;
  bool header_written = false;
  AVPixelFormat pix_fmt = AV_PIX_FMT_YUV420P;
  bool full_range = false;

  // yuv420p when the encoder takes it, else its first format.
  static AVPixelFormat PickPixelFormat(const AVCodec* enc) {
    if (!enc->pix_fmts) return AV_PIX_FMT_YUV420P;
    for (const AVPixelFormat* f = enc->pix_fmts; *f != AV_PIX_FMT_NONE; ++f) {
      if (*f == AV_PIX_FMT_YUV420P) return *f;
    }
    for (const AVPixelFormat* f = enc->pix_fmts; *f != AV_PIX_FMT_NONE; ++f) {
      if (*f == AV_PIX_FMT_YUVJ420P) return *f;
    }
    return enc->pix_fmts[0];
  }
  bool closed = false;

  [[noreturn]] void Fail(const std::string& problem) const {
    ThrowInputError(path, problem);
  }

  const AVCodec* FindEncoder() {
    const AVCodec* c = avcodec_find_encoder_by_name(options.codec.c_str());
    if (c) return c;
    for (const char* name : {"libx264", "libopenh264", "mpeg4"}) {
      if (options.codec == name) continue;
      c = avcodec_find_encoder_by_name(name);
      if (c) {
        Warn(path + ": encoder '" + options.codec +
             "' is not in this FFmpeg build; using '" + name + "'");
        return c;
      }
    }
    Fail("no H.264 or MPEG-4 encoder in this FFmpeg build");
  }

  void Open(double fps) {
    ffmpeg::QuietLog();
    if (options.rotation_deg < 0)
      options.rotation_deg = (options.rotation_deg % 360 + 360) % 360;
    if (width <= 0 || height <= 0 || width % 2 || height % 2) {
      Fail("frame size " + std::to_string(width) + "x" +
           std::to_string(height) + " must be positive and even (yuv420p)");
    }
    if (!(fps > 0) || !std::isfinite(fps)) {
      Fail("frame rate must be > 0 (got " + std::to_string(fps) + ")");
    }
    options.Check();
    rate = av_d2q(fps, 1000000);
    file = std::make_unique<AtomicFile>(path);
    const std::string& temp = file->temp_path();

    AVFormatContext* raw = nullptr;
    std::string container = options.container;
    if (container.empty()) {
      // The temp name hides the extension: guess from the final path.
      const AVOutputFormat* guess =
          av_guess_format(nullptr, path.c_str(), nullptr);
      container = guess ? guess->name : "mp4";
    }
    int r = avformat_alloc_output_context2(&raw, nullptr, container.c_str(),
                                           temp.c_str());
    if (r < 0 || !raw) {
      Fail("cannot create the '" + container +
           "' muxer: " + ffmpeg::ErrorText(r));
    }
    format.reset(raw);

    const AVCodec* enc = FindEncoder();
    encoder = enc->name;
    codec.reset(avcodec_alloc_context3(enc));
    if (!codec) Fail("out of memory allocating the encoder");
    codec->width = width;
    codec->height = height;
    codec->framerate = rate;
    codec->time_base = av_inv_q(rate);
    pix_fmt = PickPixelFormat(enc);
    codec->pix_fmt = pix_fmt;
    codec->sample_aspect_ratio = AVRational{1, 1};
    codec->colorspace = AVCOL_SPC_SMPTE170M;
    codec->color_primaries = AVCOL_PRI_SMPTE170M;
    codec->color_trc = AVCOL_TRC_SMPTE170M;
    full_range = encoder == "mjpeg";
    codec->color_range = full_range ? AVCOL_RANGE_JPEG : AVCOL_RANGE_MPEG;
    codec->chroma_sample_location = AVCHROMA_LOC_CENTER;
    codec->thread_count = options.threads;
    if (format->oformat->flags & AVFMT_GLOBALHEADER) {
      codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    }
    ffmpeg::Dictionary codec_options;
    if (encoder == "mjpeg") {
      codec->flags |= AV_CODEC_FLAG_QSCALE;
      codec->global_quality =
          FF_QP2LAMBDA * std::max(2, std::min(31, 2 + options.crf * 29 / 51));
    }
    if (encoder == "libx264" || encoder == "libx265") {
      codec_options.Set("crf", std::to_string(options.crf));
      codec_options.Set("preset", options.preset);
    } else if (encoder == "mpeg4") {
      // Map CRF 0..51 onto MPEG-4 quantiser 2..31.
      const int q = std::max(2, std::min(31, 2 + options.crf * 29 / 51));
      codec->flags |= AV_CODEC_FLAG_QSCALE;
      codec->global_quality = FF_QP2LAMBDA * q;
    }
    r = avcodec_open2(codec.get(), enc, codec_options.get());
    if (r < 0) {
      Fail("cannot open the " + encoder + " encoder (preset '" +
           options.preset + "'?): " + ffmpeg::ErrorText(r));
    }
    stream = avformat_new_stream(format.get(), nullptr);
    if (!stream) Fail("out of memory creating the video stream");
    stream->time_base = codec->time_base;
    stream->avg_frame_rate = rate;
    r = avcodec_parameters_from_context(stream->codecpar, codec.get());
    if (r < 0) Fail("bad encoder parameters: " + ffmpeg::ErrorText(r));
    if (options.rotation_deg % 360 != 0) {
      if (options.rotation_deg % 90 != 0)
        Fail("rotation must be a multiple of 90 degrees");
#if LIBAVFORMAT_VERSION_MAJOR >= 61
      AVPacketSideData* sd = av_packet_side_data_new(
          &stream->codecpar->coded_side_data,
          &stream->codecpar->nb_coded_side_data, AV_PKT_DATA_DISPLAYMATRIX,
          9 * sizeof(int32_t), 0);
      uint8_t* data = sd ? sd->data : nullptr;
#else
      uint8_t* data = av_stream_new_side_data(stream, AV_PKT_DATA_DISPLAYMATRIX,
                                              9 * sizeof(int32_t));
#endif
      if (!data) Fail("cannot add rotation metadata");
      av_display_rotation_set(reinterpret_cast<int32_t*>(data),
                              static_cast<double>(options.rotation_deg));
    }

    r = avio_open(&format->pb, temp.c_str(), AVIO_FLAG_WRITE);
    if (r < 0) Fail("cannot create the video file: " + ffmpeg::ErrorText(r));
    ffmpeg::Dictionary mux_options;
    if (options.faststart) mux_options.Set("movflags", "+faststart");
    r = avformat_write_header(format.get(), mux_options.get());
    if (r < 0) Fail("cannot write the MP4 header: " + ffmpeg::ErrorText(r));
    header_written = true;

    frame = ffmpeg::AllocFrame();
    packet = ffmpeg::AllocPacket();
    if (!frame || !packet) Fail("out of memory allocating frames");
    frame->format = pix_fmt;
    frame->width = width;
    frame->height = height;
    frame->colorspace = codec->colorspace;
    frame->color_range = codec->color_range;
    r = av_frame_get_buffer(frame.get(), 0);
    if (r < 0) Fail("cannot allocate a frame: " + ffmpeg::ErrorText(r));

    sws.reset(sws_getContext(width, height, AV_PIX_FMT_BGR24, width, height,
                             pix_fmt, SWS_BILINEAR, nullptr, nullptr, nullptr));
    if (!sws) Fail("cannot create the BGR to YUV converter");
    // BT.601 limited range, as tagged on the stream.
    int* inv_table = nullptr;
    int* table = nullptr;
    int src_range = 0, dst_range = 0, brightness = 0, contrast = 0,
        saturation = 0;
    if (sws_getColorspaceDetails(sws.get(), &inv_table, &src_range, &table,
                                 &dst_range, &brightness, &contrast,
                                 &saturation) >= 0) {
      sws_setColorspaceDetails(
          sws.get(), inv_table, 1, sws_getCoefficients(SWS_CS_ITU601),
          full_range ? 1 : 0, brightness, contrast, saturation);
    }
  }

  void Drain(bool flushing) {
    for (;;) {
      int r = avcodec_receive_packet(codec.get(), packet.get());
      if (r == AVERROR(EAGAIN) && !flushing) return;
      if (r == AVERROR_EOF) return;
      if (r < 0) Fail("encoding failed: " + ffmpeg::ErrorText(r));
      av_packet_rescale_ts(packet.get(), codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      r = av_interleaved_write_frame(format.get(), packet.get());
      if (r < 0) Fail("cannot write video data: " + ffmpeg::ErrorText(r));
    }
  }

  void Write(const cv::Mat& bgr) {
    if (closed) throw std::logic_error(path + ": Write() after Close()");
    if (bgr.type() != CV_8UC3 || bgr.cols != width || bgr.rows != height) {
      throw std::invalid_argument(
          path + ": frame must be CV_8UC3 " + std::to_string(width) + "x" +
          std::to_string(height) + ", got " + std::to_string(bgr.cols) + "x" +
          std::to_string(bgr.rows) + " type " + std::to_string(bgr.type()));
    }
    int r = av_frame_make_writable(frame.get());
    if (r < 0) Fail("cannot reuse a frame: " + ffmpeg::ErrorText(r));
    const uint8_t* src[4] = {bgr.data, nullptr, nullptr, nullptr};
    int src_stride[4] = {static_cast<int>(bgr.step[0]), 0, 0, 0};
    sws_scale(sws.get(), src, src_stride, 0, height, frame->data,
              frame->linesize);
    frame->pts = frames++;
    r = avcodec_send_frame(codec.get(), frame.get());
    if (r < 0) Fail("encoding failed: " + ffmpeg::ErrorText(r));
    Drain(false);
  }

  void Close() {
    if (closed) return;
    int r = avcodec_send_frame(codec.get(), nullptr);
    if (r < 0 && r != AVERROR_EOF)
      Fail("encoder flush failed: " + ffmpeg::ErrorText(r));
    Drain(true);
    r = av_write_trailer(format.get());
    if (r < 0) Fail("cannot finish the MP4 file: " + ffmpeg::ErrorText(r));
    r = avio_closep(&format->pb);
    if (r < 0) Fail("cannot close the video file: " + ffmpeg::ErrorText(r));
    file->Commit();
    closed = true;
  }
};

VideoWriter::VideoWriter(const std::string& path, int width, int height,
                         double fps, const VideoWriterOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->options = options;
  impl_->width = width;
  impl_->height = height;
  impl_->Open(fps);
}

VideoWriter::~VideoWriter() {
  if (!impl_) return;
  // Free FFmpeg objects (closing the temp file) before AtomicFile removes it.
  impl_->sws.reset();
  impl_->codec.reset();
  impl_->format.reset();
  impl_->file.reset();
}

void VideoWriter::Write(const cv::Mat& bgr) {
  ThrowIfInterrupted();  // SIGINT/SIGTERM: stop at the next frame
  impl_->Write(bgr);
}
void VideoWriter::Close() { impl_->Close(); }
const std::string& VideoWriter::path() const { return impl_->path; }
std::string VideoWriter::encoder_name() const { return impl_->encoder; }
long VideoWriter::frames_written() const { return impl_->frames; }

}  // namespace coplanar
