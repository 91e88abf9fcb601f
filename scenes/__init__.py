"""Scene modules of taichi_srsph (installed as ``taichi_srsph.scenes``).

Each module defines ``SCENES``, a list of :class:`taichi_srsph.scene.Scene`; the registry in
:mod:`taichi_srsph.scene` collects them by name (``python -m taichi_srsph list``).
"""
