# filled in by later parts
