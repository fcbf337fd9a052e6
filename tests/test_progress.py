"""The progress protocol (stitchmesh.progress): the silent default and a bar's status line."""

from stitchmesh.progress import SilentBar, show_status, silent


def test_silent_stages_take_updates_and_show_nothing(capsys):
    with silent("meshing", 3, unit="subarea") as bar:
        assert isinstance(bar, SilentBar)
        bar.update()
        bar.update(2)
        show_status(bar, "done 3")  # a bar without a status line: nothing happens
    with silent("renumbering") as bar:
        bar.update()
    assert capsys.readouterr() == ("", "")


def test_show_status_uses_the_bars_status_line():
    class Bar:
        shown = None

        def set_postfix_str(self, text):
            self.shown = text

    bar = Bar()
    show_status(bar, "done 1, failed 0, remaining 2")
    assert bar.shown == "done 1, failed 0, remaining 2"
