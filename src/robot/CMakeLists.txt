# Module robot: sources are added to the fras library as they are written.
