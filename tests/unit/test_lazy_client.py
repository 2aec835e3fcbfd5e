"""A dask client is opened only when a run needs one (pipeline.run.scheduler)."""
from pipeline.run import scheduler
from pipeline.run.scheduler import LazyClient


class _Closing:
    def __init__(self, log):
        self.log = log

    def close(self):
        self.log.append("closed")


def test_a_lazy_client_inside_another_opens_the_outer_one_only_when_asked(monkeypatch):
    log = []
    monkeypatch.setattr(scheduler, "open_client",
                        lambda workers, address: log.append("opened") or (_Closing(log), None))
    with LazyClient(2) as outer:
        with LazyClient(2, None, outer):
            pass
        assert log == []
        with LazyClient(2, None, outer) as inner:
            assert inner() is outer()
        # the inner one leaves the outer's client open
        assert log == ["opened"]
    assert log == ["opened", "closed"]
