/* bench_render: frames per second of each view at 1024 x 1024 with 1e4 and
 * 1e5 synthetic grains (full particle data, so each frame also bins the
 * grains with fields_compute, as granrender does for such files).
 *   render         = view(s) + overlays into the frame image
 *   render+encode  = that plus libx264 encoding (mp4_write), wall clock of
 *                    the pipeline: mp4_write hands the frame to the movie's
 *                    encoder thread, so frame k+1 is drawn while k encodes
 *   encode alone   = mp4_write of the same frames, already drawn
 *   ratio          = render+encode / encode alone (goal >= 0.8)
 *   CPU ms/frame   = CPU time of the whole process (all threads) per frame
 * Usage: bench_render [FRAMES (default 40) [VIEW]]. Encoding times include
 * the encoder's final flush (x264 looks 30 frames ahead); render+encode and
 * encode alone alternate REPS times and the best of each is printed. Prints
 * a Markdown table; results go to tests/bench/RESULTS-render.md by hand. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <libavutil/log.h>

#include "glctx.h"
#include "layout.h"
#include "mp4.h"
#include "pngio.h"
#include "simfile.h"
#include "view.h"

#define PI   3.14159265358979323846
#define SIZE 1024
#define REPS 2 /* turns of render + encode against encode alone */

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* CPU seconds of the whole process (all threads: llvmpipe's, x264's, the
 * movie's encoder thread): on a shared machine wall-clock figures swing
 * with other jobs' load, CPU per frame much less. */
static double cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* A layer of depth 8 in a square box, with an f/4-like square wave on top. */
static void make_grains(size_t n, double L, float *pos, float *vel, unsigned seed)
{
    srand(seed);
    double ph = 0.7 * seed; /* the wave moves from frame to frame */
    for (size_t k = 0; k < n; k++) {
        double x = L * rand() / (RAND_MAX + 1.0), y = L * rand() / (RAND_MAX + 1.0);
        double z = 0.5 + 8.0 * rand() / (RAND_MAX + 1.0);
        z += 2.0 * (1 + sin(2 * PI * x / 20 + ph) * sin(2 * PI * y / 20));
        pos[3 * k] = (float)x;
        pos[3 * k + 1] = (float)y;
        pos[3 * k + 2] = (float)z;
        for (int d = 0; d < 3; d++)
            vel[3 * k + d] = (float)(2.0 * rand() / RAND_MAX - 1.0);
    }
}

typedef struct result {
    double render, both;
} result;

/* Encode `frames` frames cycling through the NSET rendered images. */
static int encode_alone(image *const *im, int nset, int frames, double *fps, double *cpu_ms,
                        char *err, size_t errlen)
{
    mp4_opts mo = {.fps = 25, .crf = 20};
    mp4 *m = mp4_open("bench_encode.mp4", SIZE, SIZE, &mo, err, errlen);
    if (!m)
        return -1;
    double t0 = now(), c0 = cpu();
    for (int f = 0; f < frames; f++) {
        const image *x = im[f % nset];
        if (mp4_write(m, image_cpixels(x), image_stride(x), err, errlen)) {
            mp4_close(m, NULL, 0);
            return -1;
        }
    }
    if (mp4_close(m, err, errlen))
        return -1;
    *fps = frames / (now() - t0);
    *cpu_ms = 1e3 * (cpu() - c0) / frames;
    return 0;
}

static int measure(int kind, size_t n, int frames, glctx *gl, double fps[6], char *err,
                   size_t errlen)
{
    enum { NSET = 4 }; /* distinct frames, cycled, so the encoder sees motion */
    double L = sqrt(n / 8.0);
    float *pos = malloc(NSET * n * 3 * sizeof(float)), *vel = malloc(NSET * n * 3 * sizeof(float));
    simfile_info in = {.path = "synthetic",
                       .frames = (size_t)frames,
                       .has = SIMFILE_POSITION | SIMFILE_VELOCITY,
                       .n = n,
                       .geom = {.dimension = 3,
                                .lx = L,
                                .ly = L,
                                .field_cell = 1,
                                .slab_y = L / 2,
                                .slab_width = 1e9,
                                .gamma = 7,
                                .fstar = 0.85,
                                .depth = 8,
                                .period = 3.3},
                       .particles = n};
    view_opts o;
    view_opts_default(&o);
    o.frames = (size_t)frames;
    int rc = -1;
    view *v = view_create(kind, &in, SIMFILE_POSITION | SIMFILE_VELOCITY, &o, gl, err, errlen);
    layout *lay = NULL;
    mp4 *m = NULL;
    image *copy[NSET] = {NULL};
    if (!v || !pos || !vel)
        goto done;
    simfile_frame fr[NSET];
    for (unsigned s = 0; s < NSET; s++) {
        make_grains(n, L, pos + s * 3 * n, vel + s * 3 * n, s + 1);
        fr[s] = (simfile_frame){.time = s,
                                .cycle = 0.25 * s,
                                .phase = 0,
                                .gamma = 7,
                                .plate_z = 0,
                                .n = n,
                                .pos = pos + s * 3 * n,
                                .vel = vel + s * 3 * n};
        if (view_scan(v, &fr[s], err, errlen))
            goto done;
    }
    if (view_fix_range(v, err, errlen))
        goto done;
    lay = layout_create(SIZE, SIZE, &v, 1, NULL, 0, 1, err, errlen);
    if (!lay)
        goto done;
    double t0 = now(), c0 = cpu();
    for (int f = 0; f < frames; f++)
        if (layout_draw(lay, &in, &fr[f % NSET], (size_t)f, err, errlen))
            goto done;
    fps[0] = frames / (now() - t0);
    fps[3] = 1e3 * (cpu() - c0) / frames;
    /* the same frames, already drawn, for the encoder alone */
    for (int s = 0; s < NSET; s++) {
        copy[s] = image_create(SIZE, SIZE, err, errlen);
        if (!copy[s] || layout_draw(lay, &in, &fr[s], (size_t)s, err, errlen))
            goto done;
        image_blit(copy[s], layout_image(lay), 0, 0);
    }
    char png[64]; /* the last of the set, to look at */
    snprintf(png, sizeof png, "bench_%s_%zu.png", view_name(kind), n);
    if (pngio_write(png, layout_image(lay), err, errlen))
        goto done;
    /* render + encode and encode alone take turns, REPS times, and the best
     * of each counts: other jobs' load on a shared machine comes and goes
     * within seconds, and one run of each would compare different loads */
    for (int rep = 0; rep < REPS; rep++) {
        mp4_opts mo = {.fps = 25, .crf = 20};
        m = mp4_open("bench_render.mp4", SIZE, SIZE, &mo, err, errlen);
        if (!m)
            goto done;
        double t1 = now(), c1 = cpu();
        for (int f = 0; f < frames; f++) {
            const image *im = layout_image(lay);
            if (layout_draw(lay, &in, &fr[f % NSET], (size_t)f, err, errlen) ||
                mp4_write(m, image_cpixels(im), image_stride(im), err, errlen))
                goto done;
        }
        /* the encoder holds frames back (lookahead), and its thread may still
         * be encoding: the flush belongs to the time (wall clock of the pipeline) */
        int crc = mp4_close(m, err, errlen);
        m = NULL;
        if (crc)
            goto done;
        double both = frames / (now() - t1), both_cpu = 1e3 * (cpu() - c1) / frames, enc, enc_cpu;
        if (encode_alone(copy, NSET, frames, &enc, &enc_cpu, err, errlen))
            goto done;
        if (both > fps[2]) {
            fps[2] = both;
            fps[5] = both_cpu;
        }
        if (enc > fps[1]) {
            fps[1] = enc;
            fps[4] = enc_cpu;
        }
    }
    rc = 0;
done:
    if (mp4_close(m, rc ? NULL : err, errlen))
        rc = -1;
    for (int s = 0; s < NSET; s++)
        image_destroy(copy[s]);
    layout_destroy(lay);
    view_destroy(v);
    free(pos);
    free(vel);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc > 1 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
        printf("usage: bench_render [FRAMES (default 40) [VIEW]]\n"
               "Frames per second of each view (top, height, side, momentum, spacetime) at\n"
               "%dx%d with 1e4 and 1e5 synthetic grains: drawing, encoding alone, and both;\n"
               "prints a Markdown table (tests/bench/RESULTS-render.md).\n",
               SIZE, SIZE);
        return 0;
    }
    char *end = NULL;
    long fr = argc > 1 ? strtol(argv[1], &end, 10) : 40;
    if (argc > 1 && (end == argv[1] || *end || fr < 1 || fr > 100000)) {
        fprintf(stderr,
                "bench_render: FRAMES %s: expected a whole number 1..100000 "
                "(bench_render --help)\n",
                argv[1]);
        return 2;
    }
    int frames = (int)fr;
    const char *only = argc > 2 ? argv[2] : NULL; /* one view, for profiling */
    if (argc > 3) {
        fprintf(stderr, "bench_render: unexpected argument %s (bench_render --help)\n", argv[3]);
        return 2;
    }
    char err[512];
    av_log_set_level(AV_LOG_ERROR);
    glctx *gl = glctx_create(64, 64, err, sizeof err);
    if (!gl) {
        fprintf(stderr, "bench_render: %s\n", err);
        return 1;
    }
    printf("GL: %s\nframe %dx%d, %d frames per figure\n\n", glctx_renderer(gl), SIZE, SIZE, frames);
    printf("| view | grains | render fps | encode alone fps | render+encode fps | ratio | "
           "CPU ms/frame: render | encode | both |\n"
           "|---|---|---|---|---|---|---|---|---|\n");
    static const int kinds[] = {FIELDS_VIEW_TOP, FIELDS_VIEW_HEIGHT, FIELDS_VIEW_SIDE,
                                FIELDS_VIEW_MOMENTUM, FIELDS_VIEW_SPACETIME};
    static const size_t counts[] = {10000, 100000};
    for (size_t c = 0; c < 2; c++)
        for (size_t k = 0; k < 5; k++) {
            double fps[6] = {0, 0, 0, 0, 0, 0};
            if (only && strcmp(only, view_name(kinds[k])))
                continue;
            if (measure(kinds[k], counts[c], frames, gl, fps, err, sizeof err)) {
                fprintf(stderr, "bench_render: %s\n", err);
                glctx_destroy(gl);
                return 1;
            }
            printf("| %s | %zu | %.1f | %.1f | %.1f | %.2f | %.1f | %.1f | %.1f |\n",
                   view_name(kinds[k]), counts[c], fps[0], fps[1], fps[2], fps[2] / fps[1], fps[3],
                   fps[4], fps[5]);
            fflush(stdout);
        }
    glctx_destroy(gl);
    return 0;
}
