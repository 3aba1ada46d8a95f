"""Text from a file or a user is shown as text in a real headless Chromium, never run as markup.

viser renders markdown with raw HTML unsanitised, so a map YAML whose ``image`` is an ``<img>``
tag made the page fetch its ``src`` (docs/security.md, "What the page shows"). The page's
requests are recorded: the tag is shown as its letters and nothing is fetched.
"""

from __future__ import annotations

from typing import Iterator

import pytest

from browser_harness import Ui, need_a_browser, open_ui, wait_for

need_a_browser()
pytestmark = pytest.mark.browser

TAG = "<img src=fetched-by-the-page.png>"
YAML = f'image: "{TAG}"\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n'


@pytest.fixture(scope="module")
def ui(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Ui]:
    with open_ui(tmp_path_factory.mktemp("escaping")) as out:
        yield out


def test_a_tag_in_a_map_yaml_is_shown_as_its_letters_and_nothing_is_fetched(ui: Ui) -> None:
    requested: list[str] = []
    ui.page.on("request", lambda request: requested.append(request.url))
    ui.page.get_by_role("tab", name="Files").click()
    upload = ui.page.locator("input[type=file]")
    upload.set_input_files(files=[{"name": "<b>bold</b>.yaml", "mimeType": "application/x-yaml",
                                   "buffer": YAML.encode()}])
    waiting = ui.page.get_by_text("waits for its image")
    wait_for(lambda: waiting.count() > 0)
    shown = waiting.first.inner_text()
    assert TAG in shown and "<b>bold</b>.yaml" in shown  # the letters, not an image or bold type
    assert ui.page.locator("img[src*='fetched-by-the-page']").count() == 0
    ui.settle()
    assert not [url for url in requested if "fetched-by-the-page" in url]
    ui.page.get_by_role("button", name="Cancel the YAML").click()


def test_a_label_and_a_formula_that_read_as_markdown_images_are_shown_as_typed(ui: Ui) -> None:
    s = ui.session
    s.set_mode("ltl")
    node = s.add_spec_node(1.0, 1.0, "q1")
    s.set_spec_node(node, label="![](q3) & q1")  # "!G q3 & q1", which markdown reads as an image of q3
    s.select_spec_node(node)
    wait_for(lambda: ui.page.get_by_text("Selected graph node").count() > 0)
    assert "![](q3) & q1" in ui.page.get_by_text("Selected graph node").first.inner_text()
    s.set_formula("![](q3) & F q1")
    wait_for(lambda: ui.page.get_by_text("Formula (typed)").count() > 0)
    assert "![](q3) & F q1" in ui.page.get_by_text("Formula (typed)").first.inner_text()
    assert ui.page.locator("img[src='q3']").count() == 0
