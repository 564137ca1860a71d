/* avcheck: MP4 read-back with a full decode (see avcheck.h). */
#include "avcheck.h"

#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/pixdesc.h>
#include <stdio.h>
#include <string.h>

static void take_frame(avcheck_info *o, const AVFrame *f)
{
    o->frames++;
    unsigned long sum = 0;
    for (int y = 0; y < f->height; y++)
        for (int x = 0; x < f->width; x++)
            sum += f->data[0][y * f->linesize[0] + x];
    o->mean_y = (unsigned char)(sum / ((unsigned long)f->width * f->height));
}

static void drain(AVCodecContext *dec, AVFrame *f, avcheck_info *o)
{
    while (avcodec_receive_frame(dec, f) == 0)
        take_frame(o, f);
}

int avcheck_read(const char *path, avcheck_info *o)
{
    memset(o, 0, sizeof *o);
    AVFormatContext *fc = NULL;
    AVCodecContext *dec = NULL;
    AVPacket *pkt = av_packet_alloc();
    AVFrame *f = av_frame_alloc();
    int rc = -1;
    if (avformat_open_input(&fc, path, NULL, NULL) < 0 || avformat_find_stream_info(fc, NULL) < 0)
        goto done;
    int si = av_find_best_stream(fc, AVMEDIA_TYPE_VIDEO, -1, -1, NULL, 0);
    if (si < 0)
        goto done;
    AVCodecParameters *par = fc->streams[si]->codecpar;
    snprintf(o->codec, sizeof o->codec, "%s", avcodec_get_name(par->codec_id));
    const char *pf = av_get_pix_fmt_name(par->format);
    snprintf(o->pix_fmt, sizeof o->pix_fmt, "%s", pf ? pf : "?");
    o->width = par->width;
    o->height = par->height;
    o->color_primaries = par->color_primaries;
    o->color_trc = par->color_trc;
    o->colorspace = par->color_space;
    o->duration = fc->duration > 0 ? fc->duration / (double)AV_TIME_BASE : 0.0;
    o->fps = av_q2d(fc->streams[si]->avg_frame_rate);
    const AVCodec *c = avcodec_find_decoder(par->codec_id);
    dec = c ? avcodec_alloc_context3(c) : NULL;
    if (!dec || avcodec_parameters_to_context(dec, par) < 0 || avcodec_open2(dec, c, NULL) < 0)
        goto done;
    while (av_read_frame(fc, pkt) >= 0) {
        if (pkt->stream_index == si) {
            o->packets++;
            if (avcodec_send_packet(dec, pkt) < 0)
                o->decode_errors++;
            drain(dec, f, o);
        }
        av_packet_unref(pkt);
    }
    avcodec_send_packet(dec, NULL);
    drain(dec, f, o);
    rc = 0;
done:
    avcodec_free_context(&dec);
    avformat_close_input(&fc);
    av_packet_free(&pkt);
    av_frame_free(&f);
    return rc;
}
