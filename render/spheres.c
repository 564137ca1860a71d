/* spheres: GL impostor spheres (see spheres.h). */
#define GL_GLEXT_PROTOTYPES 1
#include "spheres.h"

#include <GL/gl.h>
#include <GL/glext.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grow.h"
#include "image.h"
#include "occlude.h"

/* One of the two ways of drawing the impostors (see spheres.h). */
typedef struct sprog {
    GLuint id;
    GLint u_cam, u_depth, u_rad, u_edge, u_size;
} sprog;

struct spheres {
    sprog quads, points;
    GLuint vao, tbo, tbo_tex, lut_tex;
    float max_point; /* largest point size the GL draws, pixels */
    float *data;     /* staging: x, y, z, value per sphere */
    size_t cap;
    size_t gl_cap; /* spheres the buffer texture holds: grown, never re-made per frame */
    occlude *occ;  /* drops grains hidden behind nearer ones before GL sees them */
};

static const char *const vs_src =
    "#version 330 core\n"
    "uniform samplerBuffer uData;\n" /* x, y, z, value */
    "uniform sampler1D uLut;\n"
    "uniform vec4 uCam;\n"   /* x0, 2/(x1-x0), z0, 2/(z1-z0) */
    "uniform vec2 uDepth;\n" /* y0, 1/(y1-y0) */
    "uniform float uRad;\n"
    "out vec2 vOff; flat out vec3 vCol; flat out float vDepth;\n"
    "const vec2 corner[6] = vec2[6](vec2(-1,-1), vec2(1,-1), vec2(1,1),\n"
    "                               vec2(-1,-1), vec2(1,1), vec2(-1,1));\n"
    "void main() {\n"
    "  vec4 d = texelFetch(uData, gl_VertexID / 6);\n"
    "  vOff = corner[gl_VertexID % 6];\n"
    /* the colour per vertex, not per fragment: llvmpipe's texture
     * sampling is costly and a grain has one colour */
    "  vCol = texture(uLut, d.w).rgb;\n"
    "  vDepth = (d.y - uDepth.x) * uDepth.y;\n"
    "  vec2 c = vec2(d.x, d.z) + uRad * vOff;\n"
    "  gl_Position = vec4((c.x - uCam.x) * uCam.y - 1.0,\n"
    "                     (c.y - uCam.z) * uCam.w - 1.0, 0.0, 1.0);\n"
    "}\n";

/* The same sphere as one point sprite of the disc's diameter: a vertex per
 * grain, no triangle set-up (llvmpipe's per-triangle cost is most of the
 * drawing when grains are a few pixels across). */
static const char *const vs_point_src =
    "#version 330 core\n"
    "uniform samplerBuffer uData;\n"
    "uniform sampler1D uLut;\n"
    "uniform vec4 uCam;\n"
    "uniform vec2 uDepth;\n"
    "uniform float uSize;\n" /* 2 r in pixels */
    "flat out vec3 vCol; flat out float vDepth;\n"
    "void main() {\n"
    "  vec4 d = texelFetch(uData, gl_VertexID);\n"
    "  vCol = texture(uLut, d.w).rgb;\n"
    "  vDepth = (d.y - uDepth.x) * uDepth.y;\n"
    "  gl_PointSize = uSize;\n"
    "  gl_Position = vec4((d.x - uCam.x) * uCam.y - 1.0,\n"
    "                     (d.z - uCam.z) * uCam.w - 1.0, 0.0, 1.0);\n"
    "}\n";

/* Ray along +y through the pixel hits the sphere at y_c - sqrt(r^2 - d^2).
 * vOff, the pixel's offset from the centre in radii, comes from the quad's
 * corners or from the point's coordinate: the first string of the shader. */
static const char *const fs_quad_head = "#version 330 core\n"
                                        "in vec2 vOff;\n"
                                        "vec2 offset() { return vOff; }\n";
static const char *const fs_point_head = "#version 330 core\n"
                                         "vec2 offset() { return 2.0 * gl_PointCoord - 1.0; }\n";
static const char *const fs_src =
    "uniform vec2 uDepth;\n"
    "uniform float uRad;\n"
    "uniform float uEdge;\n" /* outline width as a fraction of r */
    "flat in vec3 vCol; flat in float vDepth;\n"
    "out vec4 colour;\n"
    "void main() {\n"
    "  vec2 vOff = offset();\n"
    "  float d2 = dot(vOff, vOff);\n"
    "  if (d2 > 1.0) discard;\n"
    "  gl_FragDepth = clamp(vDepth - sqrt(1.0 - d2) * uRad * uDepth.y, 0.0, 1.0);\n"
    /* a thin mid-grey rim separates touching grains of equal colour */
    "  float rim = smoothstep(1.0 - 2.0 * uEdge, 1.0 - uEdge, sqrt(d2));\n"
    "  colour = vec4(mix(vCol, vec3(0.45, 0.5, 0.6), rim), 1.0);\n"
    "}\n";

static GLuint compile(GLenum type, const char *head, const char *src, char *err, size_t errlen)
{
    GLuint sh = glCreateShader(type);
    const char *parts[2] = {head, src};
    glShaderSource(sh, head ? 2 : 1, head ? parts : &src, NULL);
    glCompileShader(sh);
    GLint ok = 0;
    glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[512] = "";
        glGetShaderInfoLog(sh, sizeof log, NULL, log);
        snprintf(err, errlen, "GL: sphere shader does not compile: %s", log);
        glDeleteShader(sh);
        return 0;
    }
    return sh;
}

static int link_program(sprog *p, const char *vs_text, const char *fs_head, char *err,
                        size_t errlen)
{
    GLuint vs = compile(GL_VERTEX_SHADER, NULL, vs_text, err, errlen);
    GLuint fs = vs ? compile(GL_FRAGMENT_SHADER, fs_head, fs_src, err, errlen) : 0;
    if (!fs) {
        if (vs)
            glDeleteShader(vs);
        return -1;
    }
    p->id = glCreateProgram();
    glAttachShader(p->id, vs);
    glAttachShader(p->id, fs);
    glLinkProgram(p->id);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(p->id, GL_LINK_STATUS, &ok);
    if (!ok) {
        snprintf(err, errlen, "GL: sphere program does not link");
        return -1;
    }
    p->u_cam = glGetUniformLocation(p->id, "uCam");
    p->u_depth = glGetUniformLocation(p->id, "uDepth");
    p->u_rad = glGetUniformLocation(p->id, "uRad");
    p->u_edge = glGetUniformLocation(p->id, "uEdge");
    p->u_size = glGetUniformLocation(p->id, "uSize");
    glUseProgram(p->id);
    glUniform1i(glGetUniformLocation(p->id, "uData"), 0);
    glUniform1i(glGetUniformLocation(p->id, "uLut"), 1);
    return 0;
}

spheres *spheres_create(char *err, size_t errlen)
{
    spheres *s = calloc(1, sizeof *s);
    if (!s) {
        snprintf(err, errlen, "GL: out of memory");
        return NULL;
    }
    s->occ = occlude_create(err, errlen);
    if (!s->occ || link_program(&s->quads, vs_src, fs_quad_head, err, errlen) ||
        link_program(&s->points, vs_point_src, fs_point_head, err, errlen)) {
        spheres_destroy(s);
        return NULL;
    }
    glGenVertexArrays(1, &s->vao); /* core profile draws need a bound VAO */
    glGenBuffers(1, &s->tbo);
    glGenTextures(1, &s->tbo_tex);
    glGenTextures(1, &s->lut_tex);
    glBindTexture(GL_TEXTURE_1D, s->lut_tex);
    glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    GLfloat range[2] = {1, 1};
    glGetFloatv(GL_POINT_SIZE_RANGE, range);
    s->max_point = range[1];
    if (glGetError() != GL_NO_ERROR) {
        snprintf(err, errlen, "GL: cannot set up the sphere renderer");
        spheres_destroy(s);
        return NULL;
    }
    return s;
}

void spheres_destroy(spheres *s)
{
    if (!s)
        return;
    if (s->quads.id)
        glDeleteProgram(s->quads.id);
    if (s->points.id)
        glDeleteProgram(s->points.id);
    if (s->vao)
        glDeleteVertexArrays(1, &s->vao);
    if (s->tbo)
        glDeleteBuffers(1, &s->tbo);
    if (s->tbo_tex)
        glDeleteTextures(1, &s->tbo_tex);
    if (s->lut_tex)
        glDeleteTextures(1, &s->lut_tex);
    occlude_destroy(s->occ);
    free(s->data);
    free(s);
}

static void clear_rgb(uint32_t c)
{
    glClearColor(IMAGE_R(c) / 255.0f, IMAGE_G(c) / 255.0f, IMAGE_B(c) / 255.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

/* The plate: a scissored clear is the cheapest filled rectangle in GL. */
static void draw_bar(const spheres_cam *cam, int w, int h, uint32_t bar, double z0, double z1)
{
    double sz = h / (cam->z1 - cam->z0);
    int y0 = (int)floor((z0 - cam->z0) * sz), y1 = (int)ceil((z1 - cam->z0) * sz);
    if (y1 <= 0 || y0 >= h || z1 <= z0)
        return;
    y0 = y0 < 0 ? 0 : y0;
    y1 = y1 > h ? h : y1;
    glEnable(GL_SCISSOR_TEST);
    glScissor(0, y0, w, y1 - y0);
    glClearColor(IMAGE_R(bar) / 255.0f, IMAGE_G(bar) / 255.0f, IMAGE_B(bar) / 255.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
}

/* Pack finite spheres as (x, y, z, unit value); returns how many. */
static size_t stage(spheres *s, size_t n, const float *pos, const float *val, const cmap *m)
{
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        const float *p = pos + 3 * i;
        if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
            continue;
        double t = val ? cmap_unit(m, val[i]) : 0.5;
        float *d = s->data + 4 * k++;
        d[0] = p[0];
        d[1] = p[1];
        d[2] = p[2];
        /* texel centre of the LUT entry, as cmap_rgb picks it */
        d[3] = isnan(t) ? 0.5f : (float)(((int)(t * (CMAP_N - 1) + 0.5) + 0.5) / CMAP_N);
    }
    return k;
}

/* Moves the spheres whose centre is inside the window (by a margin the
 * shader's rounding cannot cross) to the front of d; returns how many. */
static size_t centres_inside_first(float *d, size_t n, const spheres_cam *cam)
{
    double mx = 1e-4 * (cam->x1 - cam->x0), mz = 1e-4 * (cam->z1 - cam->z0);
    size_t a = 0;
    for (size_t i = 0; i < n; i++) {
        const float *p = d + 4 * i;
        if (p[0] > cam->x0 + mx && p[0] < cam->x1 - mx && p[2] > cam->z0 + mz &&
            p[2] < cam->z1 - mz) {
            float t[4];
            memcpy(t, d + 4 * a, sizeof t);
            memmove(d + 4 * a, p, sizeof t);
            memcpy(d + 4 * i, t, sizeof t);
            a++;
        }
    }
    return a;
}

static void upload_lut(spheres *s, const cmap *m)
{
    unsigned char rgb[CMAP_N * 3];
    for (int k = 0; k < CMAP_N; k++) {
        rgb[3 * k] = (unsigned char)IMAGE_R(m->lut[k]);
        rgb[3 * k + 1] = (unsigned char)IMAGE_G(m->lut[k]);
        rgb[3 * k + 2] = (unsigned char)IMAGE_B(m->lut[k]);
    }
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_1D, s->lut_tex);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage1D(GL_TEXTURE_1D, 0, GL_RGB8, CMAP_N, 0, GL_RGB, GL_UNSIGNED_BYTE, rgb);
}

static void set_uniforms(const sprog *p, const spheres_cam *cam, int w, double r)
{
    glUseProgram(p->id);
    glUniform4f(p->u_cam, (float)cam->x0, (float)(2.0 / (cam->x1 - cam->x0)), (float)cam->z0,
                (float)(2.0 / (cam->z1 - cam->z0)));
    glUniform2f(p->u_depth, (float)cam->y0, (float)(1.0 / (cam->y1 - cam->y0)));
    glUniform1f(p->u_rad, (float)r);
    double rpx = r * w / (cam->x1 - cam->x0);
    glUniform1f(p->u_edge, (float)(rpx > 1.0 ? 0.9 / rpx : 0.3));
    if (p->u_size >= 0)
        glUniform1f(p->u_size, (float)(2.0 * rpx));
}

int spheres_draw(spheres *s, const spheres_cam *cam, int w, int h, size_t n, const float *pos,
                 const float *val, double r, const cmap *m, uint32_t bg, uint32_t bar,
                 double bar_z0, double bar_z1, char *err, size_t errlen)
{
    if (grow((void **)&s->data, &s->cap, n, 4 * sizeof(float))) {
        snprintf(err, errlen, "GL: out of memory for %zu spheres", n);
        return -1;
    }
    glViewport(0, 0, w, h);
    clear_rgb(bg);
    draw_bar(cam, w, h, bar, bar_z0, bar_z1);
    long k = occlude_cull(s->occ, s->data, stage(s, n, pos, val, m), r, cam->x0, cam->x1, cam->z0,
                          cam->z1, err, errlen);
    if (k < 0)
        return -1;
    /* Points while the GL draws them that large, else quads. A point whose
     * centre is outside the window is clipped whole (GL 4.5, 13.5), not cut
     * at the border: those grains go last, as quads (gl_VertexID counts
     * from glDrawArrays' `first`, so the quads start at sphere ki). */
    size_t ki = k > 0 && 2.0 * r * w / (cam->x1 - cam->x0) <= s->max_point
                    ? centres_inside_first(s->data, (size_t)k, cam)
                    : 0;
    if (k > 0) {
        upload_lut(s, m);
        glActiveTexture(GL_TEXTURE0);
        glBindBuffer(GL_TEXTURE_BUFFER, s->tbo);
        if ((size_t)k > s->gl_cap) { /* storage grows by half again, then is re-used */
            s->gl_cap = (size_t)k + (size_t)k / 2;
            glBufferData(GL_TEXTURE_BUFFER, (GLsizeiptr)(s->gl_cap * 4 * sizeof(float)), NULL,
                         GL_STREAM_DRAW);
            glBindTexture(GL_TEXTURE_BUFFER, s->tbo_tex);
            glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, s->tbo);
        }
        glBufferSubData(GL_TEXTURE_BUFFER, 0, (GLsizeiptr)((size_t)k * 4 * sizeof(float)), s->data);
        glBindTexture(GL_TEXTURE_BUFFER, s->tbo_tex);
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LESS);
        glBindVertexArray(s->vao);
        if (ki > 0) {
            set_uniforms(&s->points, cam, w, r);
            glEnable(GL_PROGRAM_POINT_SIZE);
            glDrawArrays(GL_POINTS, 0, (GLsizei)ki);
            glDisable(GL_PROGRAM_POINT_SIZE);
        }
        if ((size_t)k > ki) {
            set_uniforms(&s->quads, cam, w, r);
            glDrawArrays(GL_TRIANGLES, (GLint)(6 * ki), (GLsizei)(6 * ((size_t)k - ki)));
        }
        glDisable(GL_DEPTH_TEST);
    }
    GLenum e = glGetError();
    if (e != GL_NO_ERROR) {
        snprintf(err, errlen, "GL: drawing %ld spheres failed (0x%x)", k, e);
        return -1;
    }
    return 0;
}
