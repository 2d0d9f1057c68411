"""The Orocos deployment-script (.ops) language: lexer, parser and interpreter."""
from .errors import ScriptError
from .interpreter import Interpreter, Scope
from .parser import parse
from .values import to_string

__all__ = ["Interpreter", "Scope", "ScriptError", "parse", "to_string"]
