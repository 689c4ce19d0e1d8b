/* A* over a sparse graph in C: the search of planner.astar, step for step.
 *
 * planner.astar does the same in Python when this module is not built; both pop the open
 * states in the order of the unique key (f, push number), so they expand the same states
 * and give the same distances and predecessors, bit for bit.
 *
 * search(indptr, indices, weights, h, source, goal, limit, dist, pred) -> goal reached or -1
 *     indptr (n + 1,) and indices (m,) int32, weights (m,) float64: the graph's rows in
 *     compressed sparse row form (scipy's csr_matrix). h (n,) float64: a lower bound of each
 *     node's cost to a goal (inf where none is reached); goal (n,) bool. Writes dist (n,)
 *     float64: the cost of the cheapest path found to each node (inf where none was found
 *     within ``limit``), and pred (n,) int32: each node's predecessor on it (-9999 for none).
 *     A node is opened only when its cost plus h is at most ``limit``; the search stops at
 *     the first goal it takes from the open set, whose cost is then the cheapest when h never
 *     overestimates.
 */
#include "buffers.h"
#include <math.h>
#include <stdlib.h>

#define NO_PRED (-9999)

/* The open set: a binary heap of (f, push number, node, g), least (f, push number) first. */
typedef struct {
    double f, g;
    long long seq;
    int node;
} Entry;

typedef struct {
    Entry *items;
    Py_ssize_t size, cap;
} Heap;

static int
before(const Entry *a, const Entry *b)
{
    return a->f < b->f || (a->f == b->f && a->seq < b->seq);
}

static int
heap_push(Heap *hp, Entry e)
{
    if (hp->size == hp->cap) {
        Py_ssize_t cap = hp->cap ? 2 * hp->cap : 1024;
        Entry *items = realloc(hp->items, (size_t)cap * sizeof(Entry));
        if (items == NULL) {
            return -1;
        }
        hp->items = items;
        hp->cap = cap;
    }
    Py_ssize_t k = hp->size++;
    while (k > 0) {
        Py_ssize_t parent = (k - 1) / 2;
        if (!before(&e, &hp->items[parent])) {
            break;
        }
        hp->items[k] = hp->items[parent];
        k = parent;
    }
    hp->items[k] = e;
    return 0;
}

static Entry
heap_pop(Heap *hp)
{
    Entry top = hp->items[0], last = hp->items[--hp->size];
    Py_ssize_t k = 0, n = hp->size;
    for (;;) {
        Py_ssize_t c = 2 * k + 1;
        if (c >= n) {
            break;
        }
        if (c + 1 < n && before(&hp->items[c + 1], &hp->items[c])) {
            c++;
        }
        if (!before(&hp->items[c], &last)) {
            break;
        }
        hp->items[k] = hp->items[c];
        k = c;
    }
    if (n > 0) {
        hp->items[k] = last;
    }
    return top;
}

static PyObject *
search(PyObject *module, PyObject *args)
{
    PyObject *indptr_o, *indices_o, *weights_o, *h_o, *goal_o, *dist_o, *pred_o;
    Py_ssize_t source;
    double limit;
    if (!PyArg_ParseTuple(args, "OOOOnOdOO:search", &indptr_o, &indices_o, &weights_o, &h_o,
                          &source, &goal_o, &limit, &dist_o, &pred_o)) {
        return NULL;
    }
    Py_buffer views[7];
    int got = 0;
    PyObject *result = NULL;
    Heap hp = {NULL, 0, 0};
    if (get_buffer(indptr_o, &views[0], 0, 'i', -1, "search: indptr") < 0) goto done;
    got++;
    Py_ssize_t n = views[0].len / 4 - 1;
    if (n < 1) {
        PyErr_SetString(PyExc_ValueError, "search: indptr: expected at least 2 items");
        goto done;
    }
    const int *indptr = (const int *)views[0].buf;
    Py_ssize_t m = indptr[n];
    if (get_buffer(indices_o, &views[1], 0, 'i', -1, "search: indices") < 0) goto done;
    got++;
    if (get_buffer(weights_o, &views[2], 0, 'd', -1, "search: weights") < 0) goto done;
    got++;
    if (views[1].len / 4 < m || views[2].len / 8 < m) {
        PyErr_Format(PyExc_ValueError, "search: indices and weights: expected at least %zd "
                     "items (indptr's last)", m);
        goto done;
    }
    if (get_buffer(h_o, &views[3], 0, 'd', n, "search: h") < 0) goto done;
    got++;
    if (get_buffer(goal_o, &views[4], 0, '?', n, "search: goal") < 0) goto done;
    got++;
    if (get_buffer(dist_o, &views[5], 1, 'd', n, "search: dist") < 0) goto done;
    got++;
    if (get_buffer(pred_o, &views[6], 1, 'i', n, "search: pred") < 0) goto done;
    got++;
    if (source < 0 || source >= n) {
        PyErr_Format(PyExc_ValueError, "search: source %zd: expected a node of 0..%zd", source,
                     n - 1);
        goto done;
    }
    const int *indices = (const int *)views[1].buf;
    const double *w = (const double *)views[2].buf, *h = (const double *)views[3].buf;
    const char *goal = (const char *)views[4].buf;
    double *dist = (double *)views[5].buf;
    int *pred = (int *)views[6].buf;
    for (Py_ssize_t k = 0; k < n; k++) {
        dist[k] = INFINITY;
        pred[k] = NO_PRED;
    }
    for (Py_ssize_t k = 0; k < m; k++) {
        if (indices[k] < 0 || indices[k] >= n) {
            PyErr_Format(PyExc_ValueError, "search: indices: node %d out of 0..%zd",
                         indices[k], n - 1);
            goto done;
        }
    }
    long long seq = 0;
    Py_ssize_t reached = -1;
    dist[source] = 0.0;
    Entry first = {h[source], 0.0, seq++, (int)source};
    if (first.f <= limit && heap_push(&hp, first) < 0) goto nomem;
    while (hp.size > 0) {
        Entry e = heap_pop(&hp);
        int u = e.node;
        if (e.g > dist[u]) {
            continue; /* opened again at a lower cost since */
        }
        if (goal[u]) {
            reached = u;
            break;
        }
        for (int k = indptr[u]; k < indptr[u + 1]; k++) {
            int v = indices[k];
            double g = e.g + w[k];
            if (!(g < dist[v])) {
                continue;
            }
            double f = g + h[v];
            if (!(f <= limit)) {
                continue;
            }
            dist[v] = g;
            pred[v] = u;
            Entry next = {f, g, seq++, v};
            if (heap_push(&hp, next) < 0) goto nomem;
        }
    }
    result = PyLong_FromSsize_t(reached);
    goto done;
nomem:
    PyErr_NoMemory();
done:
    free(hp.items);
    for (int k = 0; k < got; k++) {
        PyBuffer_Release(&views[k]);
    }
    return result;
}

static PyMethodDef methods[] = {
    {"search", search, METH_VARARGS,
     "search(indptr, indices, weights, h, source, goal, limit, dist, pred) -> goal or -1"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module_def = {
    PyModuleDef_HEAD_INIT, "_astar", "A* over a sparse graph, in C (see _astar.c).", -1,
    methods,
};

PyMODINIT_FUNC
PyInit__astar(void)
{
    return PyModule_Create(&module_def);
}
