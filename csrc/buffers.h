/* Buffer checks shared by the package's C modules (amoeba_bullet._raycast, planner._astar).
 *
 * get_buffer() gets a C-contiguous buffer of native items of one kind: 'd' float64,
 * '?' bool, 'q' int64, 'i' int32; a wrong type or size raises ValueError naming the
 * argument instead of touching memory the caller does not own.
 */
#ifndef AMOEBA_BUFFERS_H
#define AMOEBA_BUFFERS_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>

/* Whether a buffer's struct format is one native item of ``kind``: 'd' float64, '?' bool,
 * 'q' int64, 'i' int32. */
static int
format_matches(const char *format, Py_ssize_t itemsize, char kind)
{
    if (format == NULL) {
        return 0;
    }
    if (format[0] == '@' || format[0] == '=') {
        format++;
    }
#if PY_LITTLE_ENDIAN
    else if (format[0] == '<') {
        format++;
    }
#else
    else if (format[0] == '>' || format[0] == '!') {
        format++;
    }
#endif
    if (format[0] == '\0' || format[1] != '\0') {
        return 0;
    }
    switch (kind) {
    case 'd':
        return format[0] == 'd' && itemsize == 8;
    case '?':
        return format[0] == '?' && itemsize == 1;
    case 'q':
        return (format[0] == 'q' || format[0] == 'l') && itemsize == 8;
    case 'i':
        return (format[0] == 'i' || format[0] == 'l') && itemsize == 4;
    }
    return 0;
}

/* Get a C-contiguous buffer of items of ``kind`` (see format_matches): exactly ``count``
 * of them, or any number when ``count`` < 0 (the caller reads view->len). */
static int
get_buffer(PyObject *obj, Py_buffer *view, int writable, char kind, Py_ssize_t count,
           const char *name)
{
    const char *type = kind == 'd' ? "float64" : kind == '?' ? "bool"
                       : kind == 'i' ? "int32" : "int64";
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0) {
        PyErr_Clear();
        PyErr_Format(PyExc_ValueError, "%s: expected a C-contiguous%s array of %s", name,
                     writable ? ", writable" : "", type);
        return -1;
    }
    if (!format_matches(view->format, view->itemsize, kind)) {
        PyErr_Format(PyExc_ValueError, "%s: expected %s items, got items of format '%s'",
                     name, type, view->format ? view->format : "B");
        PyBuffer_Release(view);
        return -1;
    }
    if (count >= 0 && view->len != count * view->itemsize) {
        PyErr_Format(PyExc_ValueError, "%s: expected %zd %s items, got %zd", name, count, type,
                     view->len / view->itemsize);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

#endif
