"""Scene -> pixels: the Renderer, the uploaded GpuScene, the render graph and its passes."""
