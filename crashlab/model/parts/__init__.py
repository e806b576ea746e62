"""The parts of the crash model, one module each (the paper's Figure 7 and Table 6).

Every part module has a frozen ``Params`` dataclass (its scenario fields, see
``crashlab.model.params``) and one entry point ``add(assembly, params)`` that adds its bodies,
joints, forces and sensors to the shared :class:`~crashlab.model.assembly.Assembly` and
declares the signals it produces. ``crashlab.model.build`` lists which parts make which
collision type.
"""
