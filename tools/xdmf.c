/* xdmf: XDMF 3 sidecar of a sim.h5 run store (see xdmf.h, docs/FORMAT.md). */
#include "xdmf.h"

#include <errno.h>
#include <fcntl.h>
#include <libgen.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "h5read.h"

typedef struct xw {
    FILE *fp;
    h5r *f;
    const h5r_info *in;
    char ref[4200]; /* the sim.h5 reference, XML-escaped */
    double *time;   /* [frames] */
} xw;

static void xml_escape(const char *s, char *out, size_t outlen)
{
    size_t o = 0;
    for (; *s && o + 7 < outlen; s++) {
        const char *r = *s == '&'   ? "&amp;"
                        : *s == '<' ? "&lt;"
                        : *s == '>' ? "&gt;"
                        : *s == '"' ? "&quot;"
                                    : NULL;
        if (r)
            o += (size_t)snprintf(out + o, outlen - o, "%s", r);
        else
            out[o++] = *s;
    }
    out[o] = '\0';
}

/* sim.h5 by its file name when the sidecar sits in the same directory (XDMF
 * readers resolve it from the sidecar's directory), else by absolute path. */
static int h5_reference(xw *w, const char *h5path, const char *xdmfpath, char *err, size_t errlen)
{
    char a[4096], b[4096];
    snprintf(a, sizeof a, "%s", h5path);
    snprintf(b, sizeof b, "%s", xdmfpath);
    char *h5real = realpath(h5path, NULL);
    char *h5dir = realpath(dirname(a), NULL);
    char *xdir = realpath(dirname(b), NULL);
    int rc = 0;
    if (!h5real || !h5dir) {
        snprintf(err, errlen, "%s: %s", h5path, strerror(errno));
        rc = 1;
    } else if (!xdir) {
        snprintf(err, errlen, "%s: no such directory for the sidecar", xdmfpath);
        rc = 2;
    } else {
        snprintf(a, sizeof a, "%s", h5path);
        const char *name = strcmp(h5dir, xdir) ? h5real : basename(a);
        if (strpbrk(name, ":|")) { /* the separators of FILE:PATH|HYPERSLAB */
            snprintf(err, errlen,
                     "%s: a sidecar cannot name a file whose path holds ':' or '|' "
                     "(rename it)",
                     name);
            rc = 2;
        } else {
            xml_escape(name, w->ref, sizeof w->ref);
        }
    }
    free(h5real);
    free(h5dir);
    free(xdir);
    return rc;
}

/* One frame t of `set`: rows from row 0, columns col0 .. col0+ncols-1 (ncols
 * 0: the whole rank-2 frame), as a hyperslab of the dataset in sim.h5 in
 * the form of ParaView's Xdmf3 readers, FILE:PATH|START:STRIDE:COUNT:DIMS
 * (they do not read XDMF's HyperSlab or Function items). */
static void frame_item(xw *w, int set, size_t t, size_t rows, size_t col0, size_t ncols,
                       const char *ind)
{
    const h5r_shape *sh = h5r_get_shape(w->f, set);
    FILE *fp = w->fp;
    fprintf(fp, "%s<DataItem Dimensions=\"%zu", ind, rows);
    if (ncols > 1)
        fprintf(fp, " %zu", ncols);
    fprintf(fp, "\" NumberType=\"Float\" Precision=\"4\" Format=\"HDF\">%s:%s|", w->ref,
            h5r_set_path(set));
    if (sh->rank == 3)
        fprintf(fp, "%zu 0 %zu:1 1 1:1 %zu %zu:%zu %zu %zu", t, col0, rows, ncols, sh->len,
                sh->rows, sh->cols);
    else
        fprintf(fp, "%zu 0:1 1:1 %zu:%zu %zu", t, rows, sh->len, sh->rows);
    fprintf(fp, "</DataItem>\n");
}

/* A Polyvertex topology of n points with its ids 0 .. n-1, once per point
 * count at the top of the Domain; the grids include it whole by name
 * (Xdmf3 makes no cells without ids, and empties an ids item that two
 * topologies share). */
static void topology_item(FILE *fp, size_t n)
{
    fprintf(fp,
            "    <Topology Name=\"points%zu\" TopologyType=\"Polyvertex\" NumberOfElements=\"%zu\" "
            "NodesPerElement=\"1\">\n      <DataItem Dimensions=\"%zu\" NumberType=\"Int\" "
            "Format=\"XML\">",
            n, n, n);
    for (size_t i = 0; i < n; i++)
        fprintf(fp, i % 20 == 19 ? "%zu\n" : "%zu ", i);
    fprintf(fp, "</DataItem>\n    </Topology>\n");
}

static void frame_grid_begin(xw *w, const char *name, size_t t)
{
    fprintf(w->fp, "      <Grid Name=\"%s\" GridType=\"Uniform\">\n", name);
    fprintf(w->fp, "        <Time Value=\"%.9g\"/>\n", w->time[t]);
}

/* Grains (or the slab's) at frame t as unconnected points. */
static void points_grid(xw *w, const char *name, int pos, int vel, size_t t, size_t n)
{
    FILE *fp = w->fp;
    frame_grid_begin(w, name, t);
    fprintf(
        fp,
        "        <xi:include xpointer=\"xpointer(//Xdmf/Domain/Topology[@Name='points%zu'])\"/>\n",
        n);
    fprintf(fp, "        <Geometry GeometryType=\"XYZ\">\n");
    frame_item(w, pos, t, n, 0, 3, "          ");
    fprintf(fp, "        </Geometry>\n");
    if (h5r_get_shape(w->f, vel)) {
        fprintf(fp,
                "        <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n");
        frame_item(w, vel, t, n, 0, 3, "          ");
        fprintf(fp, "        </Attribute>\n");
        fprintf(fp, "        <Attribute Name=\"p_x\" AttributeType=\"Scalar\" Center=\"Node\">\n");
        frame_item(w, vel, t, n, 0, 1, "          ");
        fprintf(fp, "        </Attribute>\n");
    }
    fprintf(fp, "      </Grid>\n");
}

/* Cell size and lower-left corner of a field: the group's attributes, else
 * the box divided into the stored cells (FORMAT.md, "View fields"). */
static void field_grid(const xw *w, const h5r_shape *sh, double cell[2], double origin[2])
{
    const layer_geom *in = &w->in->geom;
    size_t nx = sh->rank == 3 ? sh->cols : sh->rows, ny = sh->rank == 3 ? sh->rows : 1;
    double fall_cell[2] = {in->lx / (double)nx,
                           in->dimension == 2 ? in->field_cell : in->ly / (double)ny};
    double fall_origin[2] = {in->cylinder ? -in->lx / 2 : 0.0, in->dimension == 2
                                                                   ? -fall_cell[1] / 2
                                                               : in->cylinder ? -in->ly / 2
                                                                              : 0.0};
    for (int k = 0; k < 2; k++) {
        cell[k] = isfinite(sh->cell[k]) && sh->cell[k] > 0 ? sh->cell[k] : fall_cell[k];
        origin[k] = isfinite(sh->origin[k]) ? sh->origin[k] : fall_origin[k];
    }
    if (sh->rank == 2 && !(isfinite(sh->cell[1]) && sh->cell[1] > 0))
        cell[1] = isfinite(fall_cell[1]) && fall_cell[1] > 0 ? fall_cell[1] : 1.0;
}

/* The grid fields (rank 3) at frame t on one mesh, or the strip (rank 2). */
static void fields_grid(xw *w, const char *name, const int *sets, int nsets, size_t t)
{
    FILE *fp = w->fp;
    const h5r_shape *sh = h5r_get_shape(w->f, sets[0]);
    size_t nx = sh->rank == 3 ? sh->cols : sh->rows, ny = sh->rank == 3 ? sh->rows : 1;
    double cell[2], origin[2];
    field_grid(w, sh, cell, origin);
    frame_grid_begin(w, name, t);
    /* XDMF orders the axes z y x, slowest first; one cell thick in z at 0 */
    fprintf(fp, "        <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"1 %zu %zu\"/>\n",
            ny + 1, nx + 1);
    fprintf(fp,
            "        <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
            "          <DataItem Dimensions=\"3\" Format=\"XML\">0 %.9g %.9g</DataItem>\n"
            "          <DataItem Dimensions=\"3\" Format=\"XML\">1 %.9g %.9g</DataItem>\n"
            "        </Geometry>\n",
            origin[1], origin[0], cell[1], cell[0]);
    for (int k = 0; k < nsets; k++) {
        fprintf(fp, "        <Attribute Name=\"%s\" AttributeType=\"Scalar\" Center=\"Cell\">\n",
                h5r_set_name(sets[k]));
        frame_item(w, sets[k], t, sh->rows, 0, sh->rank == 3 ? sh->cols : 0, "          ");
        fprintf(fp, "        </Attribute>\n");
    }
    fprintf(fp, "      </Grid>\n");
}

static void collection_begin(FILE *fp, const char *name)
{
    fprintf(fp, "    <Grid Name=\"%s\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
            name);
}

/* The 2-D fields share one mesh; a field stored on another grid is refused
 * (the store writes them all on the grid of [output] field_cell). */
static int grid_sets(xw *w, int *sets, int *nsets, char *err, size_t errlen)
{
    *nsets = 0;
    const h5r_shape *first = NULL;
    for (int k = H5R_FIELD0; k < H5R_NSETS; k++) {
        const h5r_shape *sh = h5r_get_shape(w->f, k);
        if (!sh || sh->rank != 3)
            continue;
        if (first && (sh->rows != first->rows || sh->cols != first->cols)) {
            snprintf(err, errlen,
                     "%s: %s is %zu x %zu, unlike %s (%zu x %zu): one field grid expected",
                     w->in->path, h5r_set_path(k), sh->rows, sh->cols, h5r_set_path(sets[0]),
                     first->rows, first->cols);
            return 1;
        }
        first = first ? first : sh;
        sets[(*nsets)++] = k;
    }
    return 0;
}

static int cmp_size(const void *a, const void *b)
{
    size_t x = *(const size_t *)a, y = *(const size_t *)b;
    return x < y ? -1 : x > y;
}

/* The point counts the Polyvertex grids need topologies for: the grains' n and
 * every slab count (counts[frames] holds the slab's, 0 without a slab). */
static void write_topologies(xw *w, const size_t *counts)
{
    size_t nf = w->in->frames, m = 0;
    size_t *u = malloc((nf + 1) * sizeof *u);
    if (!u)
        return; /* the caller checks the stream's error state */
    if (h5r_get_shape(w->f, H5R_POSITION))
        u[m++] = w->in->n;
    for (size_t t = 0; counts && t < nf; t++)
        if (counts[t] > 0)
            u[m++] = counts[t];
    qsort(u, m, sizeof *u, cmp_size);
    for (size_t k = 0; k < m; k++)
        if (k == 0 || u[k] != u[k - 1])
            topology_item(w->fp, u[k]);
    free(u);
}

/* Velocities are read for the rows of the positions: the same count. */
static int check_rows(const xw *w, char *err, size_t errlen)
{
    static const int pair[2][2] = {{H5R_POSITION, H5R_VELOCITY},
                                   {H5R_SLAB_POSITION, H5R_SLAB_VELOCITY}};
    for (int k = 0; k < 2; k++) {
        const h5r_shape *p = h5r_get_shape(w->f, pair[k][0]), *v = h5r_get_shape(w->f, pair[k][1]);
        if (p && v && p->rows != v->rows) {
            snprintf(err, errlen, "%s: %s has %zu rows per frame, %s %zu", w->in->path,
                     h5r_set_path(pair[k][1]), v->rows, h5r_set_path(pair[k][0]), p->rows);
            return 1;
        }
    }
    return 0;
}

static int write_body(xw *w, char *err, size_t errlen)
{
    FILE *fp = w->fp;
    const h5r_info *in = w->in;
    int sets[H5R_NSETS], nsets;
    if (grid_sets(w, sets, &nsets, err, errlen) || check_rows(w, err, errlen))
        return 1;
    size_t *counts = NULL;
    if (h5r_get_shape(w->f, H5R_SLAB_POSITION)) {
        if (!(counts = malloc(in->frames * sizeof *counts))) {
            snprintf(err, errlen, "out of memory");
            return 1;
        }
        for (size_t t = 0; t < in->frames; t++)
            if (h5r_slab_count(w->f, t, &counts[t], err, errlen)) {
                free(counts);
                return 1;
            }
    }
    fprintf(fp, "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
                "<!-- sidecar of a gransim run store: every array is one frame of a dataset "
                "in the HDF5 file named below (docs/FORMAT.md) -->\n"
                "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n"
                "  <Domain>\n");
    write_topologies(w, counts);
    if (h5r_get_shape(w->f, H5R_POSITION)) {
        collection_begin(fp, "grains");
        for (size_t t = 0; t < in->frames; t++)
            points_grid(w, "grains", H5R_POSITION, H5R_VELOCITY, t, in->n);
        fprintf(fp, "    </Grid>\n");
    }
    if (counts) {
        collection_begin(fp, "slab");
        for (size_t t = 0; t < in->frames; t++)
            if (counts[t] > 0) /* an empty slab has no grid at that time */
                points_grid(w, "slab", H5R_SLAB_POSITION, H5R_SLAB_VELOCITY, t, counts[t]);
        fprintf(fp, "    </Grid>\n");
    }
    free(counts);
    if (nsets) {
        collection_begin(fp, "fields");
        for (size_t t = 0; t < in->frames; t++)
            fields_grid(w, "fields", sets, nsets, t);
        fprintf(fp, "    </Grid>\n");
    }
    int strip = H5R_FIELD0 + 4; /* spacetime_px, [T][nx] */
    const h5r_shape *ss = h5r_get_shape(w->f, strip);
    if (ss && ss->rank == 2) {
        collection_begin(fp, "strip");
        for (size_t t = 0; t < in->frames; t++)
            fields_grid(w, "strip", &strip, 1, t);
        fprintf(fp, "    </Grid>\n");
    }
    fprintf(fp, "  </Domain>\n</Xdmf>\n");
    return 0;
}

static int read_times(xw *w, char *err, size_t errlen)
{
    w->time = malloc(w->in->frames * sizeof *w->time);
    if (!w->time) {
        snprintf(err, errlen, "out of memory");
        return 1;
    }
    if (!(w->in->has & H5R_HAS_SCALAR(H5R_TIME))) {
        for (size_t t = 0; t < w->in->frames; t++)
            w->time[t] = (double)t;
        return 0;
    }
    return h5r_read_series(w->f, H5R_TIME, w->time, err, errlen) ? 1 : 0;
}

static int has_content(const xw *w)
{
    for (int k = 0; k < H5R_NSETS; k++)
        if (k != H5R_VELOCITY && k != H5R_SLAB_VELOCITY && h5r_get_shape(w->f, k))
            return 1;
    return 0;
}

int xdmf_write(const char *h5path, const char *xdmfpath, int force, char *err, size_t errlen)
{
    if (!force && access(xdmfpath, F_OK) == 0) {
        snprintf(err, errlen, "%s exists; choose another --xdmf or pass --force to overwrite",
                 xdmfpath);
        return 2;
    }
    xw w = {0};
    w.f = h5r_open(h5path, err, errlen);
    if (!w.f)
        return strstr(err, "no such file") ? 2 : 1;
    w.in = h5r_get_info(w.f);
    int rc = h5_reference(&w, h5path, xdmfpath, err, errlen);
    if (!rc && !has_content(&w)) {
        snprintf(err, errlen,
                 "%s: no particle positions, slab or fields to show (store = none "
                 "and no [output] views)",
                 h5path);
        rc = 2;
    }
    if (!rc)
        rc = read_times(&w, err, errlen);
    char tmp[4200];
    snprintf(tmp, sizeof tmp, "%s.tmp%ld", xdmfpath, (long)getpid());
    int fd = rc ? -1 : open(tmp, O_WRONLY | O_CREAT | O_EXCL, 0666);
    if (!rc && (fd < 0 || !(w.fp = fdopen(fd, "w")))) {
        snprintf(err, errlen, "%s: cannot write: %s", xdmfpath, strerror(errno));
        if (fd >= 0)
            close(fd);
        rc = 1;
    }
    if (!rc)
        rc = write_body(&w, err, errlen);
    if (w.fp) {
        if ((fflush(w.fp) || ferror(w.fp) || fsync(fileno(w.fp))) && !rc) {
            snprintf(err, errlen, "%s: cannot write: %s", xdmfpath, strerror(errno));
            rc = 1;
        }
        fclose(w.fp);
        if (!rc && rename(tmp, xdmfpath)) {
            snprintf(err, errlen, "%s: cannot write: %s", xdmfpath, strerror(errno));
            rc = 1;
        }
        if (rc)
            unlink(tmp);
    }
    free(w.time);
    h5r_close(w.f);
    return rc;
}
