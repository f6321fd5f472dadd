"""The offline loop's fast path (:mod:`~suspension_ros.core.offline.fast_loop`)."""
