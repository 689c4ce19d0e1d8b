/* The laser scanner's per-scan work after rayTestBatch, each step one pass in C.
 *
 * amoeba_bullet.scanner falls back to the same steps in numpy when this module is not built.
 * The functions write into arrays the caller allocates (C-contiguous numpy arrays, or any
 * object exporting such a buffer, of the stated types: float64, bool, int64) and check
 * every type and size, so a wrong call raises instead of touching memory it does not own.
 *
 * ends(points, frame, out)
 *     Sensor-frame points (M, 3) into the world: out = R p + o, frame = (4, 3) rows R^T then
 *     o, summed term by term in that order (the ray starts and ends).
 *
 * read(results, dist, hit, bodies, scale, offset) -> number of hits
 *     results: rayTestBatch's sequence of (body, link, fraction, position, normal) tuples,
 *     one per ray. Writes dist[i] = fraction * scale + offset (float64), hit[i] (bool: the
 *     body id is >= 0 when ``bodies`` is given, else the fraction is below 1) and, unless
 *     ``bodies`` is None, bodies[i] (int64, -1 for a miss).
 *
 * points(dist, hit, dirs, frame, noise, range_min, range_max, z_min, z_max,
 *        ranges, points_sensor, points_world, planar) -> number of planar points
 *     For the N hits in ray order: the range r = dist (plus noise[j], clipped to the
 *     range limits, when ``noise`` is not None), the sensor-frame point dirs[i] * r, the
 *     world point R s + o with frame = (4, 3) rows R^T then o, and the world point's (x, y)
 *     appended to ``planar`` when its z lies in [z_min, z_max]. ranges[i] is inf for a miss.
 */
#include "buffers.h"
#include <math.h>

static PyObject *
to_world(PyObject *module, PyObject *args)
{
    PyObject *points_obj, *frame_obj, *out_obj;
    if (!PyArg_ParseTuple(args, "OOO:ends", &points_obj, &frame_obj, &out_obj)) {
        return NULL;
    }
    Py_buffer points_v, frame_v, out_v;
    if (get_buffer(points_obj, &points_v, 0, 'd', -1, "ends: points") < 0) {
        return NULL;
    }
    Py_ssize_t m = points_v.len / (Py_ssize_t)(3 * sizeof(double));
    if (points_v.len != m * (Py_ssize_t)(3 * sizeof(double))) {
        PyErr_Format(PyExc_ValueError, "ends: points: expected (M, 3) values, got %zd",
                     points_v.len / (Py_ssize_t)sizeof(double));
        PyBuffer_Release(&points_v);
        return NULL;
    }
    if (get_buffer(frame_obj, &frame_v, 0, 'd', 12, "ends: frame") < 0) {
        PyBuffer_Release(&points_v);
        return NULL;
    }
    if (get_buffer(out_obj, &out_v, 1, 'd', 3 * m, "ends: out") < 0) {
        PyBuffer_Release(&frame_v);
        PyBuffer_Release(&points_v);
        return NULL;
    }
    const double *e = (const double *)points_v.buf, *f = (const double *)frame_v.buf;
    double *w = (double *)out_v.buf;
    for (Py_ssize_t k = 0; k < m; k++, e += 3, w += 3) {
        w[0] = f[0] * e[0] + f[3] * e[1] + f[6] * e[2] + f[9];
        w[1] = f[1] * e[0] + f[4] * e[1] + f[7] * e[2] + f[10];
        w[2] = f[2] * e[0] + f[5] * e[1] + f[8] * e[2] + f[11];
    }
    PyBuffer_Release(&out_v);
    PyBuffer_Release(&frame_v);
    PyBuffer_Release(&points_v);
    Py_RETURN_NONE;
}

static PyObject *
read_results(PyObject *module, PyObject *args)
{
    PyObject *results, *dist_obj, *hit_obj, *bodies_obj;
    double scale, offset;
    if (!PyArg_ParseTuple(args, "OOOOdd:read", &results, &dist_obj, &hit_obj, &bodies_obj,
                          &scale, &offset)) {
        return NULL;
    }
    PyObject *seq = PySequence_Fast(results, "read: results must be a sequence");
    if (seq == NULL) {
        return NULL;
    }
    Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
    Py_buffer dist_view, hit_view, bodies_view;
    int with_bodies = bodies_obj != Py_None;
    if (get_buffer(dist_obj, &dist_view, 1, 'd', -1, "read: dist") < 0) {
        Py_DECREF(seq);
        return NULL;
    }
    Py_ssize_t n_rays = dist_view.len / (Py_ssize_t)sizeof(double);
    if (n != n_rays) {
        PyErr_Format(PyExc_RuntimeError, "rayTestBatch returned %zd results for %zd rays", n,
                     n_rays);
        PyBuffer_Release(&dist_view);
        Py_DECREF(seq);
        return NULL;
    }
    if (get_buffer(hit_obj, &hit_view, 1, '?', n, "read: hit") < 0) {
        PyBuffer_Release(&dist_view);
        Py_DECREF(seq);
        return NULL;
    }
    if (with_bodies
        && get_buffer(bodies_obj, &bodies_view, 1, 'q', n, "read: bodies") < 0) {
        PyBuffer_Release(&hit_view);
        PyBuffer_Release(&dist_view);
        Py_DECREF(seq);
        return NULL;
    }
    double *dist = (double *)dist_view.buf;
    unsigned char *hit = (unsigned char *)hit_view.buf;
    long long *bodies = with_bodies ? (long long *)bodies_view.buf : NULL;
    PyObject **items = PySequence_Fast_ITEMS(seq);
    Py_ssize_t n_hit = 0;
    int failed = 0;
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *item = items[i];
        if (!PyTuple_Check(item) || PyTuple_GET_SIZE(item) < 3) {
            PyErr_Format(PyExc_RuntimeError,
                         "rayTestBatch result %zd is not a (body, link, fraction, ...) tuple", i);
            failed = 1;
            break;
        }
        /* exact types only: no conversion method of another type can run (and change a
         * list of results under this loop) */
        PyObject *fraction_obj = PyTuple_GET_ITEM(item, 2);
        if (!PyFloat_CheckExact(fraction_obj)) {
            PyErr_Format(PyExc_RuntimeError, "rayTestBatch result %zd: the hit fraction is "
                         "not a float", i);
            failed = 1;
            break;
        }
        double fraction = PyFloat_AS_DOUBLE(fraction_obj);
        int is_hit;
        if (with_bodies) {
            PyObject *body_obj = PyTuple_GET_ITEM(item, 0);
            if (!PyLong_CheckExact(body_obj)) {
                PyErr_Format(PyExc_RuntimeError, "rayTestBatch result %zd: the body id is "
                             "not an int", i);
                failed = 1;
                break;
            }
            long long body = PyLong_AsLongLong(body_obj);
            if (body == -1 && PyErr_Occurred()) {
                failed = 1;
                break;
            }
            bodies[i] = body;
            is_hit = body >= 0;
        } else {
            is_hit = fraction < 1.0;  /* a hit's fraction is below 1, a miss's exactly 1 */
        }
        double d = fraction * scale;
        d += offset;
        dist[i] = d;
        hit[i] = (unsigned char)is_hit;
        n_hit += is_hit;
    }
    if (with_bodies) {
        PyBuffer_Release(&bodies_view);
    }
    PyBuffer_Release(&hit_view);
    PyBuffer_Release(&dist_view);
    Py_DECREF(seq);
    if (failed) {
        return NULL;
    }
    return PyLong_FromSsize_t(n_hit);
}

static PyObject *
scan_points(PyObject *module, PyObject *args)
{
    PyObject *dist_obj, *hit_obj, *dirs_obj, *frame_obj, *noise_obj;
    PyObject *ranges_obj, *sensor_obj, *world_obj, *planar_obj;
    double range_min, range_max, z_min, z_max;
    if (!PyArg_ParseTuple(args, "OOOOOddddOOOO:points", &dist_obj, &hit_obj, &dirs_obj,
                          &frame_obj, &noise_obj, &range_min, &range_max, &z_min, &z_max,
                          &ranges_obj, &sensor_obj, &world_obj, &planar_obj)) {
        return NULL;
    }
    Py_buffer views[9];
    int got = 0;
    PyObject *result = NULL;
    Py_buffer *ranges_v = &views[0], *sensor_v = &views[1], *dist_v = &views[2],
              *hit_v = &views[3], *dirs_v = &views[4], *frame_v = &views[5],
              *world_v = &views[6], *planar_v = &views[7], *noise_v = &views[8];
    int with_noise = noise_obj != Py_None;
    /* the number of rays from ``ranges``, the number of hits from ``points_sensor`` */
    if (get_buffer(ranges_obj, ranges_v, 1, 'd', -1, "points: ranges") < 0) goto done;
    got = 1;
    Py_ssize_t n = ranges_v->len / (Py_ssize_t)sizeof(double);
    if (get_buffer(sensor_obj, sensor_v, 1, 'd', -1, "points: sensor") < 0) goto done;
    got = 2;
    Py_ssize_t n_hit = sensor_v->len / (Py_ssize_t)(3 * sizeof(double));
    if (sensor_v->len != n_hit * (Py_ssize_t)(3 * sizeof(double))) {
        PyErr_Format(PyExc_ValueError, "points: sensor: expected (N, 3) values, got %zd",
                     sensor_v->len / (Py_ssize_t)sizeof(double));
        goto done;
    }
    if (get_buffer(dist_obj, dist_v, 0, 'd', n, "points: dist") < 0) goto done;
    got = 3;
    if (get_buffer(hit_obj, hit_v, 0, '?', n, "points: hit") < 0) goto done;
    got = 4;
    if (get_buffer(dirs_obj, dirs_v, 0, 'd', 3 * n, "points: dirs") < 0) goto done;
    got = 5;
    if (get_buffer(frame_obj, frame_v, 0, 'd', 12, "points: frame") < 0) goto done;
    got = 6;
    if (get_buffer(world_obj, world_v, 1, 'd', 3 * n_hit, "points: world") < 0) goto done;
    got = 7;
    if (get_buffer(planar_obj, planar_v, 1, 'd', 2 * n_hit, "points: planar") < 0) goto done;
    got = 8;
    if (with_noise) {
        if (get_buffer(noise_obj, noise_v, 0, 'd', n_hit, "points: noise") < 0) goto done;
        got = 9;
    }
    const double *dist = (const double *)dist_v->buf;
    const unsigned char *hit = (const unsigned char *)hit_v->buf;
    const double *dirs = (const double *)dirs_v->buf;
    const double *f = (const double *)frame_v->buf;
    const double *noise = with_noise ? (const double *)noise_v->buf : NULL;
    double *ranges = (double *)ranges_v->buf;
    double *sensor = (double *)sensor_v->buf;
    double *world = (double *)world_v->buf;
    double *planar = (double *)planar_v->buf;
    Py_ssize_t j = 0, m = 0;
    for (Py_ssize_t i = 0; i < n; i++) {
        if (!hit[i]) {
            ranges[i] = INFINITY;
            continue;
        }
        if (j == n_hit) {
            PyErr_Format(PyExc_ValueError, "points: more than %zd hits in the hit mask", n_hit);
            goto done;
        }
        double r = dist[i];
        if (with_noise) {
            r += noise[j];
            r = r < range_min ? range_min : r;
            r = r > range_max ? range_max : r;
        }
        ranges[i] = r;
        double sx = dirs[3 * i] * r, sy = dirs[3 * i + 1] * r, sz = dirs[3 * i + 2] * r;
        double *s = sensor + 3 * j, *w = world + 3 * j;
        s[0] = sx;
        s[1] = sy;
        s[2] = sz;
        /* frame rows 0-2 are the sensor axes in the world, row 3 the origin */
        w[0] = f[0] * sx + f[3] * sy + f[6] * sz + f[9];
        w[1] = f[1] * sx + f[4] * sy + f[7] * sz + f[10];
        w[2] = f[2] * sx + f[5] * sy + f[8] * sz + f[11];
        if (w[2] >= z_min && w[2] <= z_max) {
            planar[2 * m] = w[0];
            planar[2 * m + 1] = w[1];
            m++;
        }
        j++;
    }
    if (j != n_hit) {
        PyErr_Format(PyExc_ValueError, "points: %zd hits in the hit mask, %zd expected", j,
                     n_hit);
        goto done;
    }
    result = PyLong_FromSsize_t(m);
done:
    for (int k = 0; k < got; k++) {
        PyBuffer_Release(&views[k]);
    }
    return result;
}

static PyMethodDef methods[] = {
    {"ends", to_world, METH_VARARGS, "ends(points, frame, out): out = R p + o"},
    {"read", read_results, METH_VARARGS,
     "read(results, dist, hit, bodies, scale, offset) -> number of hits"},
    {"points", scan_points, METH_VARARGS,
     "points(dist, hit, dirs, frame, noise, range_min, range_max, z_min, z_max, ranges, "
     "points_sensor, points_world, planar) -> number of planar points"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module_def = {
    PyModuleDef_HEAD_INIT, "_raycast",
    "The laser scanner's per-scan work after rayTestBatch, in C (see _raycast.c).", -1,
    methods,
};

PyMODINIT_FUNC
PyInit__raycast(void)
{
    return PyModule_Create(&module_def);
}
