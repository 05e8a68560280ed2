"""The FMU entry scripts. The build copies each to the root of its FMU's resources, beside the
embedded packages; pythonfmu's loader finds the class by the text ``class Name(Fmi2Slave):``."""
