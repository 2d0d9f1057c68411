"""Frequency-domain analysis of measured loops (thesis 2.3-2.4), generic over any traces.

* ``frf``: the three-point FRF (S, PS, P = -PS S^-1, coherence) from CSV traces;
* ``rga``: RGA and RGA number, transformations between spaces (wheel -> robot);
* ``loops``: margins per direction (python-control) and the decentralised MIMO criterion;
* ``mu``: bounds of the structured singular value for a diagonal structure;
* ``script``: a deployment script's controller and matrices, without running it;
* ``identify``: a two-mass drive-train fit (where the compliance is);
* ``lti``: sampled responses of linear models (to compare with measurements);
* ``plots`` (matplotlib, optional) and ``report`` (text tables); ``cli``: ``analyze``.
"""
from .errors import AnalysisError
from .frf import FRF, Spectral, three_point
from .loops import Margins, MimoCheck, mimo_check, siso_margins
from .rga import rga, rga_number, transform

__all__ = ["AnalysisError", "FRF", "Spectral", "three_point", "Margins", "MimoCheck", "mimo_check",
           "siso_margins", "rga", "rga_number", "transform"]
