/* One-state inverse dynamics called from Python without a dispatcher in between.
 *
 * A OneState object is made per robot (serialdyn.dynamics.single) from the robot's tables, its
 * number of joints n and the address of the compiled recursion (serialdyn.dynamics.kernel,
 * one_state_address: a numba cfunc over raw pointers, the same rnea as every other one-state
 * call). Calling it with (q, dq, ddq) returns the forces (n,) as a new float64 array, or None for
 * anything it does not take as it is: other types than ndarray, another dtype, shape, layout or
 * byte order, and a state or force that is not finite. The Python path then converts or explains.
 * Nothing here knows a robot or an equation; the recursion has its one home in kernel.py.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stddef.h>
#include <stdint.h>

#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

/* Floats per body in the tables, and the scratch floats per body the recursion takes: a (3, 3),
 * r (3,) and work (12,), as kernel.STRIDE and kernel.rnea say. */
#define STRIDE 26
#define SCRATCH (9 + 3 + 12)

typedef int64_t (*recursion)(const double *tables, const double *q, const double *dq, const double *ddq,
                             double *out, double *a, double *r, double *work, int64_t n);

typedef struct {
    PyObject_HEAD
    vectorcallfunc vectorcall;
    PyArrayObject *tables; /* owned: keeps the tables' memory alive */
    npy_intp n;
    recursion fn;
    /* One scratch buffer per robot, not per call: the GIL is held from the argument checks to the
     * return (the recursion never calls back into Python), so two threads never share it at once.
     * A free-threaded interpreter re-enables the GIL on importing this module, which declares no
     * Py_mod_gil slot. */
    double *scratch;
} OneState;

static int
takes(PyObject *obj, npy_intp n)
{
    PyArrayObject *arr = (PyArrayObject *)obj;
    /* Exact ndarrays only: a subclass may define its own indexing or memory. ISCARRAY_RO holds
     * contiguous, aligned and in the machine's byte order. */
    return PyArray_CheckExact(obj) && PyArray_TYPE(arr) == NPY_DOUBLE && PyArray_NDIM(arr) == 1
           && PyArray_DIM(arr, 0) == n && PyArray_ISCARRAY_RO(arr);
}

static PyObject *
onestate_vectorcall(PyObject *callable, PyObject *const *args, size_t nargsf, PyObject *kwnames)
{
    OneState *self = (OneState *)callable;
    npy_intp n = self->n;
    if (PyVectorcall_NARGS(nargsf) != 3 || kwnames != NULL || !takes(args[0], n) || !takes(args[1], n)
        || !takes(args[2], n)) {
        Py_RETURN_NONE;
    }
    PyObject *out = PyArray_SimpleNew(1, &n, NPY_DOUBLE);
    if (out == NULL) {
        return NULL;
    }
    double *s = self->scratch;
    int64_t status = self->fn((const double *)PyArray_DATA(self->tables),
                              (const double *)PyArray_DATA((PyArrayObject *)args[0]),
                              (const double *)PyArray_DATA((PyArrayObject *)args[1]),
                              (const double *)PyArray_DATA((PyArrayObject *)args[2]),
                              (double *)PyArray_DATA((PyArrayObject *)out), s, s + 9 * n, s + 12 * n, (int64_t)n);
    if (status != 0) {
        /* A non-finite state or force: the Python path names the argument and the index. */
        Py_DECREF(out);
        Py_RETURN_NONE;
    }
    return out;
}

static PyObject *
onestate_new(PyTypeObject *type, PyObject *args, PyObject *kwds)
{
    static char *keywords[] = {"tables", "n", "address", NULL};
    PyObject *tables;
    Py_ssize_t n;
    unsigned long long address;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "O!nK:OneState", keywords, &PyArray_Type, &tables, &n, &address)) {
        return NULL;
    }
    PyArrayObject *arr = (PyArrayObject *)tables;
    if (n < 1 || address == 0) {
        PyErr_Format(PyExc_ValueError, "OneState: expected n >= 1 and a function address, got n = %zd", n);
        return NULL;
    }
    if (PyArray_TYPE(arr) != NPY_DOUBLE || PyArray_NDIM(arr) != 1 || !PyArray_ISCARRAY_RO(arr)
        || PyArray_DIM(arr, 0) != 3 + STRIDE * (npy_intp)n) {
        PyErr_Format(PyExc_ValueError, "OneState: expected tables of %zd contiguous float64 for n = %zd",
                     (Py_ssize_t)(3 + STRIDE * n), n);
        return NULL;
    }
    OneState *self = (OneState *)type->tp_alloc(type, 0);
    if (self == NULL) {
        return NULL;
    }
    self->scratch = PyMem_Malloc(sizeof(double) * SCRATCH * (size_t)n);
    if (self->scratch == NULL) {
        Py_DECREF(self);
        return PyErr_NoMemory();
    }
    Py_INCREF(tables);
    self->tables = arr;
    self->n = n;
    self->fn = (recursion)(uintptr_t)address;
    self->vectorcall = onestate_vectorcall;
    return (PyObject *)self;
}

static void
onestate_dealloc(OneState *self)
{
    PyMem_Free(self->scratch);
    Py_XDECREF(self->tables);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static PyObject *
onestate_reduce(PyObject *self, PyObject *Py_UNUSED(ignored))
{
    /* The function address belongs to this process: a pickled robot (sent to a worker process)
     * carries None in its place, which the receiving process's first call replaces. */
    return Py_BuildValue("(O())", (PyObject *)Py_TYPE(Py_None));
}

static PyMethodDef onestate_methods[] = {
    {"__reduce__", onestate_reduce, METH_NOARGS, "Unpickles as None (the address is this process's)."},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject OneStateType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "serialdyn._onestate.OneState",
    .tp_doc = PyDoc_STR("OneState(tables, n, address): the forces (n,) of one float64 state (q, dq, ddq), "
                        "or None where the caller's checks must speak."),
    .tp_basicsize = sizeof(OneState),
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_VECTORCALL,
    .tp_vectorcall_offset = offsetof(OneState, vectorcall),
    .tp_call = PyVectorcall_Call,
    .tp_new = onestate_new,
    .tp_dealloc = (destructor)onestate_dealloc,
    .tp_methods = onestate_methods,
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT,
    .m_name = "serialdyn._onestate",
    .m_doc = PyDoc_STR("One-state inverse dynamics from Python through a compiled function pointer."),
    .m_size = -1,
};

PyMODINIT_FUNC
PyInit__onestate(void)
{
    import_array();
    if (PyType_Ready(&OneStateType) < 0) {
        return NULL;
    }
    PyObject *m = PyModule_Create(&module);
    if (m == NULL) {
        return NULL;
    }
    Py_INCREF(&OneStateType);
    if (PyModule_AddObject(m, "OneState", (PyObject *)&OneStateType) < 0) {
        Py_DECREF(&OneStateType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
