# sim library: sources added as they are written
