"""Small builders shared by the tests."""
from sphsim.config import scene_from_dict


def scene(**sections):
    """A Scene from keyword sections, e.g. scene(dim=1, particles={'n': 50})."""
    return scene_from_dict(sections)


def unpermute(S, array):
    """`array` (particle axis last) back in particle-ID order."""
    return array[..., S.ids.argsort()]
