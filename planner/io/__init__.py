"""Files and their limits: ``fileformat`` (versioned files and ``Part``, the base of every piece of
a file), ``reading`` (bounded file reads) and ``atomic`` (writes that never leave half a file).
"""
