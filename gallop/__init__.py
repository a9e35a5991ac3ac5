"""gallop: energy-optimal quadruped gallops of the Unitree A1.

Data flows one way: robot (pinocchio model) -> dynamics (CasADi functions; their
analytic Jacobian in rnea_derivatives, compiled in compiled) -> gaits (contact
schedules) -> transcription (NLP; its friction pyramid and impact map in contact) ->
solve (Ipopt) -> storage (HDF5) -> verify / metrics / figures; simulate (MuJoCo) beside
them. Heavy modules are imported lazily by their users.
"""

__version__ = "0.1.0"
