/* linval's recording loop in C: the loop of linval.nonlinear.fly._make_stepper without the
 * interpreter's own work per sample.
 *
 * It calls the same Python callables (the JSBSim executive's bound run() and the property
 * nodes' bound set_double_value / get_double_value) in the same order as the generated Python
 * loop, and stores the same doubles, so a flight is the same to the bit with or without it
 * (tests/test_fly.py). What it saves is the bytecode between those calls: the loop, the
 * argument tuple of struct.pack_into and the packing itself (benchmarks/fly.py prints how much:
 * 0.8 ms of a 20 s A4 flight at 1/240 s recorded every second step, when it was written).
 *
 * step(run, setters, getters, every, r0, r1, buf, columns) flies recorded samples
 * r0 .. r1-1: before sample r it runs every steps k = (r-1)*every .. r*every-1, writing
 * setters[i](columns[i][k]) before each step, then reads getters[j]() into the doubles
 * buf[r*len(getters) + j]. ``columns`` are lists of floats (one per setter); without setters
 * the commands are constant over the call (the caller writes them where they change).
 * Signals are checked once per sample, so a KeyboardInterrupt stops a long flight.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

static PyObject *
step(PyObject *self, PyObject *args)
{
    PyObject *run, *setters, *getters, *bufobj, *columns;
    int every;
    Py_ssize_t r0, r1;
    if (!PyArg_ParseTuple(args, "OO!O!innOO!", &run, &PyTuple_Type, &setters, &PyTuple_Type,
                          &getters, &every, &r0, &r1, &bufobj, &PyTuple_Type, &columns))
        return NULL;
    Py_ssize_t ns = PyTuple_GET_SIZE(setters), ng = PyTuple_GET_SIZE(getters);
    if (PyTuple_GET_SIZE(columns) != ns) {
        PyErr_SetString(PyExc_ValueError, "one column per setter");
        return NULL;
    }
    if (every < 1 || r0 < 1 || r1 < r0) {
        PyErr_SetString(PyExc_ValueError, "every >= 1 and 1 <= r0 <= r1");
        return NULL;
    }
    for (Py_ssize_t i = 0; i < ns; i++) {
        PyObject *col = PyTuple_GET_ITEM(columns, i);
        if (!PyList_Check(col) || (r1 > r0 && PyList_GET_SIZE(col) < (r1 - 1) * every)) {
            PyErr_SetString(PyExc_ValueError, "each column a list covering the steps flown");
            return NULL;
        }
    }
    Py_buffer view;
    if (PyObject_GetBuffer(bufobj, &view, PyBUF_WRITABLE | PyBUF_C_CONTIGUOUS) < 0)
        return NULL;
    if ((Py_ssize_t)(r1 * ng * sizeof(double)) > view.len) {
        PyBuffer_Release(&view);
        PyErr_SetString(PyExc_ValueError, "buffer too small for the samples flown");
        return NULL;
    }
    double *buf = (double *)view.buf;
    for (Py_ssize_t r = r0; r < r1; r++) {
        for (Py_ssize_t k = (r - 1) * every; k < r * every; k++) {
            for (Py_ssize_t i = 0; i < ns; i++) {
                PyObject *value = PyList_GET_ITEM(PyTuple_GET_ITEM(columns, i), k);
                PyObject *o = PyObject_CallOneArg(PyTuple_GET_ITEM(setters, i), value);
                if (o == NULL)
                    goto fail;
                Py_DECREF(o);
            }
            PyObject *o = PyObject_CallNoArgs(run);
            if (o == NULL)
                goto fail;
            Py_DECREF(o);
        }
        double *row = buf + r * ng;
        for (Py_ssize_t j = 0; j < ng; j++) {
            PyObject *v = PyObject_CallNoArgs(PyTuple_GET_ITEM(getters, j));
            if (v == NULL)
                goto fail;
            double d = PyFloat_AsDouble(v);
            Py_DECREF(v);
            if (d == -1.0 && PyErr_Occurred())
                goto fail;
            row[j] = d;
        }
        if (PyErr_CheckSignals() < 0)
            goto fail;
    }
    PyBuffer_Release(&view);
    Py_RETURN_NONE;
fail:
    PyBuffer_Release(&view);
    return NULL;
}

static PyMethodDef methods[] = {
    {"step", step, METH_VARARGS,
     "step(run, setters, getters, every, r0, r1, buf, columns): fly recorded samples "
     "r0..r1-1 (see the module's source)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "linval.nonlinear._steploop",
    "linval's recording loop in C (optional: linval.nonlinear.fly falls back to Python).", -1,
    methods,
};

PyMODINIT_FUNC
PyInit__steploop(void)
{
    PyObject *m = PyModule_Create(&module);
    /* the calling convention of step(); linval.nonlinear.fly uses the module only if it
     * matches, so a stale build of an editable install falls back to the Python loop */
    if (m != NULL && PyModule_AddIntConstant(m, "ABI", 1) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
