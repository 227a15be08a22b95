"""What one page computes for a lesson, apart from drawing it: the batch of simulations (the page's own run and the variants its views overlay), the worker pool they run in, the exercise checks."""
