"""The message catalogue of the scripts: one dict per language, embedded in every page.

The keys are what frontend/src/i18n.js looks up; the values go through Django's gettext,
so the Japanese lives in one place (locale/ja/LC_MESSAGES/django.po) for templates and
scripts alike. `{name}` placeholders are filled in by the script.
"""

from __future__ import annotations

from typing import Any

from django.utils.translation import gettext_lazy as _

MESSAGES = {
    # Buyo-fu terms
    "term.symbol": _("Buyo-fu symbol"),
    "term.primitive": _("motion primitive"),
    "term.boundary": _("boundary"),
    "part.HD": _("head"),
    "part.BD": _("torso"),
    "part.RAM": _("right arm"),
    "part.LAM": _("left arm"),
    "part.LG": _("legs"),
    "case.1": _("case 1: deceleration → constant speed"),
    "case.2": _("case 2: constant speed → acceleration"),
    "case.3": _("case 3: deceleration → acceleration"),
    "case.4": _("case 4: rotation extremum"),
    "case.5": _("case 5: speed minimum"),
    "case.6": _("case 6: rest onset"),
    "case.7": _("case 7: rest offset"),
    "case.0": _("manual"),
    # library
    "library.empty": _("No captures match these filters."),
    "library.count": _("Captures: {n}"),
    "library.page": _("page {page} of {pages}"),
    "library.untitled": _("(untitled)"),
    "library.noPerformer": _("performer unknown"),
    "library.noGenre": _("no genre"),
    "card.performer": _("Performer"),
    "card.genre": _("Genre"),
    "card.duration": _("Duration"),
    # upload
    "upload.chosen": _("Chosen: {name} ({size})"),
    "upload.noFile": _("Choose a motion file first."),
    "upload.sending": _("Uploading… {pct} %"),
    "upload.reading": _("Upload done; the server is reading the file…"),
    "upload.queued": _("Segmentation queued…"),
    "upload.running": _("Segmenting… {pct} %"),
    "upload.succeeded": _("Done."),
    "upload.failed": _("The run failed: {error}"),
    "upload.open": _("Open the capture"),
    # player
    "player.play": _("Play"),
    "player.pause": _("Pause"),
    "player.frame": _("frame {frame} / {last}"),
    "player.loading": _("Loading motion…"),
    "player.noWebgl": _("This browser cannot draw WebGL; the 3-D player is unavailable."),
    # capture
    "capture.notFound": _("This capture does not exist or is private: sign in to see your own."),
    "capture.signIn": _("Sign in"),
    "capture.loadError": _("Could not load the capture: {error}"),
    "lane.unavailable": _("not available: {reason}"),
    "lane.block": _("{part} primitive {index}: {start} – {end} s ({duration} s)"),
    "lane.tick": _("boundary at {time} s (frame {frame}); {cases}"),
    "lane.filled": _("in a short gap of missing samples that was filled in: less certain"),
    "legend.filled": _("hatched: in a filled gap"),
    # runs
    "status.queued": _("queued"),
    "status.running": _("running"),
    "status.succeeded": _("succeeded"),
    "status.failed": _("failed"),
    "status.canceled": _("canceled"),
    "runs.none": _("No runs yet."),
    "runs.manual": _("manual"),
    "runs.started": _("Run started."),
    "runs.progress": _("{status} {pct} %"),
    "runs.current": _("shown"),
    "runs.show": _("Show"),
    "runs.noCurves": _("This run has no feature curves (manual run or not finished)."),
    "runs.waiting": _("Waiting for the run to finish…"),
    "compare.pick": _("Choose two runs to compare."),
    "compare.summary": _(
        "{part}: {added} added, {removed} removed, {shifted} shifted, {same} same"
    ),
    "compare.added": _("added"),
    "compare.removed": _("removed"),
    "compare.shifted": _("shifted"),
    # edit
    "edit.saved": _("Saved as manual run {id}."),
    "edit.nothing": _("Nothing to save: start editing from a run."),
    "edit.help": _(
        "Drag a boundary tick to move it; double-click a lane to add one at that time; "
        "select a tick and press Delete to remove it."
    ),
    "edit.selected": _("Selected boundary: {part} frame {frame}"),
    # score
    "score.none": _("Save a manual run to score runs against it."),
    "score.unavailable": _("not scored: {reason}"),
    # marker mapping (C3D captures)
    "role.head": _("head"),
    "role.chest": _("chest"),
    "role.root": _("waist (root)"),
    "role.right_hand": _("right hand"),
    "role.left_hand": _("left hand"),
    "role.right_foot": _("right foot"),
    "role.left_foot": _("left foot"),
    "role.right_shoulder": _("right shoulder"),
    "role.right_elbow": _("right elbow"),
    "role.left_shoulder": _("left shoulder"),
    "role.left_elbow": _("left elbow"),
    "role.right_knee": _("right knee"),
    "role.left_knee": _("left knee"),
    "role.neck": _("neck"),
    "role.right_hip": _("right hip"),
    "role.left_hip": _("left hip"),
    "markers.add": _("add a marker…"),
    "markers.addTo": _("Add a marker to {role}"),
    "markers.remove": _("Take {label} away from {role}"),
    "markers.coverage": _("Parts with markers: {have}. Still without: {missing}."),
    "markers.coverageAll": _("All five parts have markers."),
    "markers.sourceInferred": _(
        "No shipped marker map fits: the map was inferred from the labels, as listed below."
    ),
    "markers.sourceMap": _("Read with the marker map {name} ({source})."),
    "markers.sourceNone": _("No marker label names a body part: map the markers here."),
    "markers.unused": _("unused"),
    "markers.kind.given": _("given with the upload"),
    "markers.kind.default": _("shipped with the archive"),
    "markers.kind.inferred": _("inferred from the labels"),
    "markers.kind.none": _("none"),
    "markers.defaultName": _("capture map"),
    "markers.madeInBrowser": _("mapped in the browser"),
    "markers.applying": _("Saving the map and starting a run…"),
    "markers.applied": _("Map saved; the run is going. The page reloads when it is done."),
    "markers.nameFirst": _("Give the map a name first."),
    "markers.savedNamed": _("Saved as the named map {name}."),
    # cap-small: the meta line, visibility, formats, run labels, library cards
    "capture.meta": _("{format} · {fps} fps · {frames} frames · {duration}"),
    "visibility.private": _("private"),
    "visibility.internal": _("internal"),
    "visibility.public": _("public"),
    "source.hand": _("by hand"),
    "source.truth": _("truth file {name}"),
    "runs.label": _("{what} · {when} · {id}"),
    "card.primitives": _("Primitives"),
    "card.primitivesCount": _("{n} (current run)"),
    "card.noRun": _("no current run"),
    "card.latestRun": _("latest run: {method} {status}"),
    "card.poses": _("Poses across the take"),
    "library.sort": _("Sort by"),
    "upload.files": _("{n} files chosen"),
    "upload.batchItem": _("{name}: {status}"),
    "upload.batchDone": _("{ok} of {n} uploaded and segmented."),
    "upload.summary": _("Read: {frames} frames at {fps} fps, {points} points; {notes} notes."),
    # the capture's metadata panel
    "meta.saved": _("Metadata saved."),
    "meta.deleteConfirm": _("Delete this capture, its files and every run? This cannot be undone."),
    "meta.deleted": _("Deleted. Back to the library…"),
    "meta.none": _("—"),
    "meta.save": _("Save the metadata"),
    "meta.edit": _("Edit the metadata or delete the capture"),
    "meta.cancel": _("Cancel"),
    "meta.delete": _("Delete the capture"),
    "meta.unchanged": _("Nothing changed."),
    "field.title": _("Title"),
    "field.performer_name": _("Performer (original script)"),
    "field.performer_romanized": _("Performer (romanized)"),
    "field.piece": _("Piece"),
    "field.genre": _("Genre code"),
    "field.place": _("Place"),
    "field.capture_date": _("Capture date"),
    "field.capture_system": _("Capture system"),
    "field.licence": _("Licence"),
    "field.citation": _("Citation"),
    "field.tags": _("Tags (comma-separated)"),
    "field.visibility": _("Visibility"),
    "field.notes": _("Notes"),
    "field.owner": _("Owner"),
    "field.file": _("Original file"),
    "field.uploaded": _("Uploaded (UTC)"),
    # downloads
    "download.none": _("The shown run has no boundaries yet."),
    "download.aria": _("Download the shown run's {what} as {as}"),
    "download.boundaries": _("boundaries"),
    "download.primitives": _("primitives"),
    # plots
    "plot.speed": _("{point} speed"),
    "plot.stepSpeed": _("{point} step speed"),
    "plot.rotation": _("{point} rotation"),
    "plot.aria": _("{part}: speed, step speed, rotation"),
    # generic
    "word.or": _(" or "),
    "error.network": _("The server did not answer (network error)."),
    "error.status": _("The server answered {status}."),
}


# Texts the server sends in English (reasons from the core, API errors), matched by a
# regular expression (JavaScript syntax) and put into the active language by the page
# (frontend/src/i18n.js `serverText`): {1}, {2} are the groups; a group that is a body
# role ("head", "right_hand or left_hand") is translated with the role.* messages, and
# a group that is itself a server text is translated in turn.
SERVER_TEXTS: list[tuple[str, Any]] = [
    (
        r"^no joint or marker is mapped to (.+?): (.+)$",
        _("no joint or marker is mapped to {1}: {2}"),
    ),
    (r"^no joint or marker is mapped to (.+)$", _("no joint or marker is mapped to {1}")),
    (r"^the waist (.+) has no valid sample$", _("the waist {1} has no valid sample")),
    (r"^(.+) \((.+)\) has no valid sample$", _("{1} ({2}) has no valid sample")),
    (r"^no valid sample$", _("no valid sample")),
    (r"^fewer than 2 frames$", _("fewer than 2 frames")),
    (r"^the run has no boundaries for this part$", _("the run has no boundaries for this part")),
    (
        r"^marker map '(.+)' has no (.+) point \(or none of its markers is in the file\); .*$",
        _(
            "the marker map {1} has no {2} point (or none of its markers is in the file): map the part's markers"
        ),
    ),
    (
        r"^(.+): the same bytes were uploaded before as capture (\S+)$",
        _("{1}: the same bytes were uploaded before as capture {2}"),
    ),
    (
        r"^(.+): an AMC motion file needs its ASF skeleton \(field 'asf'\)$",
        _("{1}: an AMC motion file needs its ASF skeleton (field 'asf')"),
    ),
    (
        r"^(.+): (\d+) bytes is over the limit of (\d+) bytes$",
        _("{1}: {2} bytes is over the limit of {3} bytes"),
    ),
    (
        r"^(.+): unsupported file type (.+); expected one of (.+)$",
        _("{1}: unsupported file type {2}; expected one of {3}"),
    ),
    (r"^Authentication credentials were not provided\.$", _("Sign in first.")),
    (r"^You do not have permission to perform this action\.$", _("You may not do this.")),
    (r"^Not found\.?$", _("Not found.")),
    (r"^network error.*$", _("The server did not answer (network error).")),
    (r"^HTTP (\d+)$", _("The server answered {1}.")),
]


def server_texts() -> list[list[str]]:
    """[pattern, template] pairs in the active language (embedded in every page)."""
    return [[pattern, str(template)] for pattern, template in SERVER_TEXTS]


def catalogue() -> dict[str, str]:
    """The catalogue in the active language."""
    return {key: str(value) for key, value in MESSAGES.items()}
